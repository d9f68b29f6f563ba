// SPDX-License-Identifier: Apache-2.0
// specular's glTF EXT_lights_image_based and Babylon .env outputs (docs/specular.md#gltf-ext_lights_image_based).
#include "ibl_outputs.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <probe/ibl_export.h>
#include <probe/image_io.h>
#include <probe/sh_profiles.h>

namespace probe::specular {

namespace {

namespace fs = std::filesystem;
using J = nlohmann::ordered_json;
constexpr const char* kFaceNames[6] = {"px", "nx", "py", "ny", "pz", "nz"};
constexpr std::uintmax_t kMaxSceneBytes = std::uintmax_t(256) << 20;

Result<J> readScene(const std::string& path) {
    if (Status st = checkRegularFile(path); !st) return st.error();
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec || size > kMaxSceneBytes)
        return makeError(ErrorCode::InputInvalid, ec ? "cannot read the scene" : "scene larger than 256 MiB", path);
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in && !in.eof()) return makeError(ErrorCode::InputUnreadable, "cannot read the scene", path);
    J doc = J::parse(text.str(), nullptr, false);
    if (doc.is_discarded()) return makeError(ErrorCode::InputInvalid, "not a JSON glTF file (.glb is not read)", path);
    return doc;
}

// A relative URI of the scene, made relative to the output's folder instead.
void rebaseUris(J& doc, const fs::path& from, const fs::path& to) {
    for (const char* key : {"buffers", "images"}) {
        if (!doc.contains(key) || !doc[key].is_array()) continue;
        for (J& item : doc[key]) {
            if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
            const std::string uri = item["uri"];
            if (uri.starts_with("data:") || uri.find("://") != std::string::npos || fs::path(uri).is_absolute())
                continue;
            item["uri"] = fs::relative(from / uri, to).generic_string();
        }
    }
}

Status addPng(AtomicFileSet& set, const std::string& name, const CubeLevel& lv, int face, bool mirror) {
    auto png = rgbdFacePng(lv.size, lv.face(face), mirror);
    if (!png) {
        Error e = png.error();
        e.path = name;
        return e;
    }
    if (Status st = set.addText(name, std::string(png->begin(), png->end())); !st) return st;
    return {};
}

J levelEntry(const CubeLevel& lv, size_t k, J files) {
    return {{"level", k}, {"size", lv.size}, {"roughness", lv.roughness}, {"alpha", lv.alpha}, {"files", files}};
}

}  // namespace

std::vector<double> babylonLevelAlphas(int size) {
    std::vector<double> alpha{0.0};
    for (int k = 1; (1 << (k - 1)) < size; ++k) alpha.push_back(std::exp2(k / kBabylonLodGenerationScale) / size);
    return alpha;
}

Result<J> writeGltfLight(const std::vector<CubeLevel>& chain, const ShCoeffs& radiance, const std::string& out,
                         const std::string& inject, const std::vector<std::string>& inputs,
                         const std::string& generator) {
    auto data = shProfileData(ShProfile::Gltf, radiance);
    if (!data) return data.error();
    J doc = {{"asset", {{"version", "2.0"}, {"generator", generator}}}};
    fs::path dir = fs::path(out), gltf = dir / "ibl.gltf";
    std::string prefix = "specular_";
    if (!inject.empty()) {
        auto scene = readScene(inject);
        if (!scene) return scene.error();
        doc = std::move(*scene);
        gltf = fs::path(out);
        dir = gltf.parent_path();
        prefix = gltf.stem().string() + "_specular_";
        std::error_code ec;
        const fs::path from = fs::absolute(fs::path(inject).parent_path(), ec), to = fs::absolute(dir, ec);
        if (!ec && fs::weakly_canonical(from, ec) != fs::weakly_canonical(to, ec)) rebaseUris(doc, from, to);
    }
    AtomicFileSet set;
    std::vector<std::string> in = inputs;
    if (!inject.empty()) in.push_back(inject);
    set.setInputs(in);
    std::vector<std::string> uris;
    J levels = J::array();
    for (size_t k = 0; k < chain.size(); ++k) {
        J files = J::array();
        for (int f = 0; f < 6; ++f) {
            const std::string uri = prefix + std::to_string(k) + "_" + kFaceNames[f] + ".png";
            const std::string name = (dir / uri).string();
            if (Status st = addPng(set, name, chain[k], f, true); !st) return st.error();
            uris.push_back(uri);
            files.push_back(name);
        }
        levels.push_back(levelEntry(chain[k], k, files));
    }
    auto merged =
        injectGltfLight(std::move(doc), gltfImageBasedLight(*data, chain[0].size, int(chain.size()), 0), uris);
    if (!merged) {
        Error e = merged.error();
        e.path = inject;
        return e;
    }
    if (Status st = set.addText(gltf.string(), merged->dump(2) + "\n"); !st) return st.error();
    if (Status st = set.commit(); !st) return st.error();
    for (J& lv : levels) lv["files"].push_back(gltf.string());
    return levels;
}

Result<J> writeBabylonEnv(const std::vector<CubeLevel>& chain, const ShCoeffs& radiance, const std::string& out,
                          const std::vector<std::string>& inputs) {
    auto data = shProfileData(ShProfile::Gltf, radiance);
    if (!data) return data.error();
    // Babylon's glTF loader and its own .env writer: irradiance harmonics / pi, then the polynomial.
    std::array<glm::dvec3, 9> h;
    for (size_t i = 0; i < 9; ++i) {
        const J& c = (*data)["irradianceCoefficients"][i];
        h[i] = glm::dvec3(c[0].get<double>(), c[1].get<double>(), c[2].get<double>()) / M_PI;
    }
    std::vector<std::vector<uint8_t>> pngs;
    J levels = J::array();
    for (size_t k = 0; k < chain.size(); ++k) {
        for (int f = 0; f < 6; ++f) {
            auto png = rgbdFacePng(chain[k].size, chain[k].face(f), false);
            if (!png) {
                Error e = png.error();
                e.path = out;
                return e;
            }
            pngs.push_back(std::move(*png));
        }
        levels.push_back(levelEntry(chain[k], k, J::array({out})));
    }
    auto env = encodeBabylonEnv(chain[0].size, pngs, babylonPolynomialFromHarmonics(h), kBabylonLodGenerationScale);
    if (!env) return env.error();
    if (Status st = writeTextAtomic(out, std::string(env->begin(), env->end()), inputs); !st) return st.error();
    return levels;
}

}  // namespace probe::specular
