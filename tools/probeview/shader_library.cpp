// SPDX-License-Identifier: Apache-2.0
#include "shader_library.h"

#include <set>
#include <sstream>

#include "probe_shaders.h"

namespace probe::view {

std::vector<std::string> embeddedShaderNames() {
    std::vector<std::string> names;
    for (const auto& s : kEmbeddedShaders) names.emplace_back(s.name);
    return names;
}

bool embeddedShader(std::string_view name, std::string_view& source) {
    for (const auto& s : kEmbeddedShaders)
        if (s.name == name) {
            source = s.source;
            return true;
        }
    return false;
}

static Status expandInto(std::string_view name, std::set<std::string>& seen, std::string& out) {
    std::string_view src;
    if (!embeddedShader(name, src))
        return makeError(ErrorCode::InvalidArgument, "no embedded shader named '" + std::string(name) + "'");
    if (!seen.insert(std::string(name)).second) return {};
    std::istringstream in{std::string(src)};
    std::string line;
    while (std::getline(in, line)) {
        auto pos = line.find_first_not_of(" \t");
        if (pos != std::string::npos && line.compare(pos, 8, "#include") == 0) {
            auto q0 = line.find('"', pos);
            auto q1 = q0 == std::string::npos ? q0 : line.find('"', q0 + 1);
            if (q1 == std::string::npos)
                return makeError(ErrorCode::InvalidArgument, "malformed #include in " + std::string(name));
            Status s = expandInto(line.substr(q0 + 1, q1 - q0 - 1), seen, out);
            if (!s) return s;
            continue;
        }
        out += line;
        out += '\n';
    }
    return {};
}

Result<std::string> expandShader(std::string_view name, const std::vector<std::string>& defines) {
    std::set<std::string> seen;
    std::string body;
    PROBE_TRY(expandInto(name, seen, body));
    // Defines go right after the #version line (which must come first in GLSL).
    std::string defs;
    for (const auto& d : defines) defs += "#define " + d + "\n";
    auto v = body.find("#version");
    if (v == std::string::npos) return defs + body;
    auto eol = body.find('\n', v);
    return body.substr(0, eol + 1) + defs + body.substr(eol + 1);
}

}  // namespace probe::view
