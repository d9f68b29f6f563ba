// SPDX-License-Identifier: Apache-2.0
// libFuzzer target over the depfile writer (tools/common/depfile.h, docs/shadowbake.md#depfiles):
// the input is a target name and dependency names separated by NUL bytes. For any names, the
// writer either refuses one of them or writes one line `TARGET: DEP...` that reads back, by the
// rules GNU make and Ninja share (`\ ` a space, `\#` a '#', `\:` a ':', `$$` a '$'), as exactly
// the names given: no name can end early, run into the next or start a recipe.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "depfile.h"

namespace {

// The names of a depfile line, unescaped independently of the writer; false on any byte
// sequence the writer must never produce (a raw control character, an unescaped '$', '#' or
// ':' other than the one after the target, a backslash before anything but ' ', '#', ':').
bool readBack(const std::string& text, std::vector<std::string>& names) {
    if (text.empty() || text.back() != '\n') return false;
    std::string cur;
    bool in_name = false, after_target = false;
    for (size_t i = 0; i + 1 < text.size(); ++i) {
        const char c = text[i];
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
        if (c == '\\') {
            const char n = text[++i];
            if (n != ' ' && n != '#' && n != ':') return false;
            cur += n;
            in_name = true;
        } else if (c == '$') {
            if (text[++i] != '$') return false;
            cur += '$';
            in_name = true;
        } else if (c == ':') {
            if (after_target || !in_name || (text[i + 1] != ' ' && text[i + 1] != '\n')) return false;
            names.push_back(cur);
            cur.clear();
            in_name = false;
            after_target = true;
        } else if (c == ' ') {
            if (in_name) names.push_back(cur);
            cur.clear();
            in_name = false;
        } else if (c == '#') {
            return false;
        } else {
            cur += c;
            in_name = true;
        }
    }
    if (in_name) names.push_back(cur);
    return after_target;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<std::string> parts(1);
    for (size_t i = 0; i < size && parts.size() <= 64; ++i) {
        if (data[i] == 0)
            parts.emplace_back();
        else
            parts.back() += char(data[i]);
    }
    const std::string target = parts.front();
    const std::vector<std::string> deps(parts.begin() + 1, parts.end());
    std::string bad, why;
    const std::optional<std::string> text = probe::cli::depfileText(target, deps, bad, why);
    if (!text) {
        if (why.empty()) std::abort();  // a refusal always says why
        return 0;
    }
    std::vector<std::string> names;
    if (!readBack(*text, names) || names.size() != parts.size()) std::abort();
    for (size_t k = 0; k < parts.size(); ++k)
        if (names[k] != parts[k]) std::abort();
    return 0;
}
