// SPDX-License-Identifier: Apache-2.0
// docs/shadowbake.md#depfiles: one spelling read identically by GNU make 4.3 and Ninja 1.11.
#include "depfile.h"

#include <cstdio>
#include <cstring>

namespace probe::cli {

namespace {

// Bytes with a meaning to make that no escape both tools accept removes: recipes (`;`), order-only
// prerequisites (`|`), archive members (`(`), variable assignments (`=`), globs (`*?[]`); or that
// Ninja's depfile lexer ends a name at (quotes, `&<>^`` `) or keeps a backslash before.
constexpr const char* kRefused = "\"'&;<>?*[]\\^`|()=";

std::string describe(unsigned char c) {
    if (c == '\n') return "a newline";
    if (c == '\t') return "a tab";
    if (c < 0x20 || c == 0x7f) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "byte 0x%02x", c);
        return std::string("a control character (") + buf + ")";
    }
    return std::string("'") + char(c) + "'";
}

}  // namespace

std::optional<std::string> depfileEscape(const std::string& path, bool target, std::string* why) {
    auto refuse = [&](const std::string& reason) -> std::optional<std::string> {
        if (why) *why = reason;
        return std::nullopt;
    };
    if (path.empty()) return refuse("an empty name");
    if (path.front() == '~') return refuse("a leading '~' (make expands it to a home folder)");
    if (path.back() == ':') return refuse("a trailing ':'");
    std::string out;
    out.reserve(path.size() + 8);
    for (char ch : path) {
        const auto c = static_cast<unsigned char>(ch);
        if (c < 0x20 || c == 0x7f || (c < 0x80 && std::strchr(kRefused, ch)))
            return refuse(describe(c) + ", which make and Ninja cannot both read in a depfile");
        if (target && ch == '%') return refuse("'%', which makes the depfile rule a make pattern rule");
        switch (ch) {
            case ' ':
                out += "\\ ";
                break;
            case '$':
                out += "$$";
                break;
            case '#':
                out += "\\#";
                break;
            case ':':
                out += "\\:";
                break;
            default:
                out += ch;
        }
    }
    return out;
}

std::string printablePath(const std::string& path) {
    std::string out;
    for (char ch : path) {
        const auto c = static_cast<unsigned char>(ch);
        if (c == '\n')
            out += "\\n";
        else if (c == '\r')
            out += "\\r";
        else if (c == '\t')
            out += "\\t";
        else if (c < 0x20 || c == 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02x", c);
            out += buf;
        } else
            out += ch;
    }
    return out;
}

std::optional<std::string> depfileText(const std::string& target, const std::vector<std::string>& deps,
                                       std::string& bad, std::string& why) {
    auto t = depfileEscape(target, true, &why);
    if (!t) {
        bad = target;
        return std::nullopt;
    }
    std::string text = *t + ":";
    for (const std::string& d : deps) {
        auto e = depfileEscape(d, false, &why);
        if (!e) {
            bad = d;
            return std::nullopt;
        }
        text += " " + *e;
    }
    return text + "\n";
}

}  // namespace probe::cli
