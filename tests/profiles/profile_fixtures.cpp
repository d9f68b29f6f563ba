// SPDX-License-Identifier: Apache-2.0
// probe_profile_fixtures: writes the inputs of the profile consumer tests.
//   --json FILE     fixture for the node tests (tests/js): the radiance, 100 normals, the oracle
//                   irradiance E(n) = evalMatrices(irradianceMatrices(L), n) at each, and the
//                   `data` member of the threejs, gltf and babylon profiles.
//   --snippets DIR  DIR/probe_irradiance.glsl and DIR/probe_irradiance.hlsl (renderShProfile
//                   output), compiled as C++ by probe_profile_snippet_tests.
#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include <probe/sh_profiles.h>

#include "profile_fixture_data.h"

namespace {

bool writeFile(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) std::fprintf(stderr, "probe_profile_fixtures: error: %s: cannot write\n", path.c_str());
    return static_cast<bool>(out);
}

bool renderTo(probe::ShProfile p, const probe::ShCoeffs& l, std::string& text) {
    probe::Result<std::string> r = probe::renderShProfile(p, l, probe::UnityFrame::GltfImport);
    if (!r.ok()) {
        std::fprintf(stderr, "probe_profile_fixtures: error: %s\n", r.error().message.c_str());
        return false;
    }
    text = r.value();
    return true;
}

int writeJson(const std::string& path) {
    const probe::ShCoeffs l = probe::profile_fixture::radiance();
    const std::vector<glm::dvec3> normals = probe::profile_fixture::normals();
    const probe::IrradianceMatrices m = probe::irradianceMatrices(l);
    nlohmann::ordered_json j;
    j["description"] =
        "probe_profile_fixtures: glTF-frame radiance L, unit normals n (glTF frame) and "
        "the irradiance E(n) = evalMatrices(irradianceMatrices(L), n); profiles.X is the "
        "`data` member of `shproject --format X` for this L";
    j["radiance"] = nlohmann::ordered_json::array();
    for (const auto& c : l.rgb) j["radiance"].push_back({c.r, c.g, c.b});
    j["normals"] = nlohmann::ordered_json::array();
    j["irradiance"] = nlohmann::ordered_json::array();
    for (const auto& n : normals) {
        const glm::dvec3 e = probe::evalMatrices(m, n);
        j["normals"].push_back({n.x, n.y, n.z});
        j["irradiance"].push_back({e.r, e.g, e.b});
    }
    for (const char* name : {"threejs", "gltf", "babylon"}) {
        std::string text;
        if (!renderTo(*probe::parseShProfile(name), l, text)) return 1;
        j["profiles"][name] = nlohmann::ordered_json::parse(text);
    }
    return writeFile(path, j.dump(1) + "\n") ? 0 : 4;
}

int writeSnippets(const std::string& dir) {
    const probe::ShCoeffs l = probe::profile_fixture::radiance();
    std::string glsl, hlsl;
    if (!renderTo(probe::ShProfile::Glsl, l, glsl) || !renderTo(probe::ShProfile::Hlsl, l, hlsl)) return 1;
    return writeFile(dir + "/probe_irradiance.glsl", glsl) && writeFile(dir + "/probe_irradiance.hlsl", hlsl) ? 0 : 4;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 3 && std::string(argv[1]) == "--json") return writeJson(argv[2]);
    if (argc == 3 && std::string(argv[1]) == "--snippets") return writeSnippets(argv[2]);
    std::fprintf(stderr, "usage: probe_profile_fixtures --json FILE | --snippets DIR\n");
    return 1;
}
