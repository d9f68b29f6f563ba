// SPDX-License-Identifier: Apache-2.0
#include "cli_common.h"
#include "completion.h"

#include <clocale>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <locale>
#include <sstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

namespace probe::cli {

std::string versionString(const std::string& tool) { return tool + " " + PROBE_VERSION; }

std::string Reporter::describe(const Error& e) const {
    const auto it = m_hints.find(e.hint);
    return it == m_hints.end() ? e.message : e.message + it->second;
}

int Reporter::error(int exit_code, const std::string& path, const std::string& message) const {
    if (m_json) {
        nlohmann::json j = {{"tool", m_tool}, {"code", exit_code}, {"path", path}, {"message", message}};
        std::cerr << j.dump() << std::endl;
    } else if (path.empty()) {
        std::cerr << m_tool << ": error: " << message << std::endl;
    } else {
        std::cerr << m_tool << ": error: " << path << ": " << message << std::endl;
    }
    return exit_code;
}

void Reporter::warning(const std::string& path, const std::string& message) const {
    if (m_quiet) return;
    if (m_json) {
        nlohmann::json j = {{"tool", m_tool}, {"level", "warning"}, {"path", path}, {"message", message}};
        std::cerr << j.dump() << std::endl;
    } else {
        std::cerr << m_tool << ": warning: " << (path.empty() ? "" : path + ": ") << message << std::endl;
    }
}

void Reporter::note(const std::string& path, const std::string& message) const {
    if (m_quiet) return;
    if (m_json) {
        nlohmann::json j = {{"tool", m_tool}, {"level", "note"}, {"path", path}, {"message", message}};
        std::cerr << j.dump() << std::endl;
    } else {
        std::cerr << m_tool << ": note: " << (path.empty() ? "" : path + ": ") << message << std::endl;
    }
}

void initProcess() {
    std::locale::global(std::locale::classic());
    std::setlocale(LC_ALL, "C");
    std::ios::sync_with_stdio(false);
}

void addVersionFlag(CLI::App& app, const std::string& tool) { app.set_version_flag("--version", versionString(tool)); }

void addCommonFlags(CLI::App& app, bool& quiet) {
    app.add_flag("-q,--quiet", quiet, "only print errors");
    app.add_flag("--json-errors")->description("errors as JSON objects on stderr, one per line");
}

bool parse(CLI::App& app, int argc, char** argv, Reporter& reporter, int& exit_code) {
    if (argc == 2 && std::string(argv[1]) == "--bash-completion") {  // docs/build.md#completions
        std::cout << bashCompletion(app, reporter.tool());
        exit_code = kExitOk;
        return false;
    }
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--json-errors") reporter.setJson(true);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        exit_code = app.exit(e);
        return false;
    } catch (const CLI::CallForAllHelp& e) {
        exit_code = app.exit(e);
        return false;
    } catch (const CLI::CallForVersion& e) {
        exit_code = app.exit(e);
        return false;
    } catch (const CLI::ParseError& e) {
        std::string msg = e.what();
        for (char& c : msg)
            if (c == '\n') c = ' ';
        exit_code = reporter.error(kExitUsage, "", msg + " (see --help)");
        return false;
    }
    return true;
}

Progress::Progress(const std::string& label, bool quiet) : m_label(label) {
    m_enabled = !quiet && isatty(STDERR_FILENO);
}

Progress::~Progress() { finish(); }

void Progress::update(long long done, long long total) {
    if (!m_enabled || total <= 0) return;
    int pct = int(100 * done / total);
    if (pct == m_last) return;
    m_last = pct;
    int bar = pct * 30 / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", m_label.c_str(), bar, "##############################", 30 - bar, "",
                 pct);
    std::fflush(stderr);
}

void Progress::finish() {
    if (m_enabled && m_last >= 0) {
        std::fprintf(stderr, "\r%*s\r", int(m_label.size()) + 40, "");
        std::fflush(stderr);
    }
    m_last = -1;
    m_enabled = false;
}

static void prettyInto(const nlohmann::ordered_json& j, int indent, std::string& out) {
    const std::string pad(size_t(indent) * 2, ' '), pad_in(size_t(indent + 1) * 2, ' ');
    if (j.is_object()) {
        if (j.empty()) {
            out += "{}";
            return;
        }
        out += "{\n";
        bool first = true;
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (!first) out += ",\n";
            first = false;
            out += pad_in + nlohmann::ordered_json(it.key()).dump() + ": ";
            prettyInto(it.value(), indent + 1, out);
        }
        out += "\n" + pad + "}";
    } else if (j.is_array()) {
        bool scalars = true;
        for (const auto& e : j) scalars = scalars && !e.is_structured();
        if (scalars) {
            out += j.dump();  // compact: "[1.0,0.5,0.25]"
            return;
        }
        out += "[\n";
        for (size_t k = 0; k < j.size(); ++k) {
            out += pad_in;
            prettyInto(j[k], indent + 1, out);
            out += k + 1 < j.size() ? ",\n" : "\n";
        }
        out += pad + "]";
    } else {
        out += j.dump();
    }
}

std::string prettyJson(const nlohmann::ordered_json& j) {
    std::string out;
    prettyInto(j, 0, out);
    out += "\n";
    return out;
}

Result<std::string> readTextInput(const std::string& path) {
    std::ostringstream ss;
    if (path == "-") {
        ss << std::cin.rdbuf();
        if (std::cin.bad()) return makeError(ErrorCode::InputUnreadable, "cannot read standard input", "-");
        return ss.str();
    }
    std::ifstream f(path, std::ios::binary);
    if (!f) return makeError(ErrorCode::InputUnreadable, "cannot open file", path);
    ss << f.rdbuf();
    if (f.bad()) return makeError(ErrorCode::InputUnreadable, "read error", path);
    return ss.str();
}

Result<std::vector<std::string>> expandFaces(const std::string& faces) {
    std::vector<std::string> out;
    const size_t pct = faces.find("%s");
    if (pct != std::string::npos) {
        if (faces.find("%s", pct + 2) != std::string::npos)
            return makeError(ErrorCode::InvalidArgument, "--faces pattern must contain exactly one %s");
        for (const char* f : {"px", "nx", "py", "ny", "pz", "nz"})
            out.push_back(faces.substr(0, pct) + f + faces.substr(pct + 2));
        return out;
    }
    size_t start = 0;
    while (true) {
        const size_t comma = faces.find(',', start);
        out.push_back(faces.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (out.size() != 6)
        return makeError(ErrorCode::InvalidArgument,
                         "--faces needs six comma-separated files (+X,-X,+Y,-Y,+Z,-Z) or a pattern with %s; got " +
                             std::to_string(out.size()));
    for (const auto& f : out)
        if (f.empty()) return makeError(ErrorCode::InvalidArgument, "--faces has an empty file name");
    return out;
}

}  // namespace probe::cli
