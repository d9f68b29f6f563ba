// SPDX-License-Identifier: Apache-2.0
// RGBD, glTF EXT_lights_image_based and Babylon.js .env (docs/specular.md#rgbd).
#include <probe/ibl_export.h>

#include <algorithm>
#include <cmath>

#include <probe/image_io.h>

namespace probe {

namespace {

constexpr const char* kExtension = "EXT_lights_image_based";
constexpr double kBabylonGamma = 2.2;  // LinearEncodePowerApprox: toGammaSpace / toLinearSpace
constexpr double kEpsilon = 1e-7;      // maxEps
constexpr uint8_t kEnvMagic[8] = {0x86, 0x16, 0x87, 0x96, 0xf6, 0xd6, 0x96, 0x36};

uint8_t unorm8(double v) { return uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); }

Error invalid(const std::string& m) { return makeError(ErrorCode::InputInvalid, m); }

}  // namespace

void rgbdEncode(const float* rgb, size_t texels, uint8_t* rgba) {
    for (size_t t = 0; t < texels; ++t) {
        const float* c = rgb + 3 * t;
        const double m = std::max({kEpsilon, double(c[0]), double(c[1]), double(c[2])});
        const double d = std::min(std::floor(std::max(kRgbdMaxRange / m, 1.0)), 255.0) / 255.0;
        for (int k = 0; k < 3; ++k) rgba[4 * t + k] = unorm8(std::pow(std::max(0.0, c[k] * d), 1.0 / kBabylonGamma));
        rgba[4 * t + 3] = unorm8(d);
    }
}

void rgbdDecode(const uint8_t* rgba, size_t texels, float* rgb) {
    for (size_t t = 0; t < texels; ++t) {
        const double d = rgba[4 * t + 3] / 255.0;
        for (int k = 0; k < 3; ++k) rgb[3 * t + k] = float(std::pow(rgba[4 * t + k] / 255.0, kBabylonGamma) / d);
    }
}

Result<std::vector<uint8_t>> rgbdFacePng(int size, const float* rgb, bool mirror) {
    const size_t n = size_t(std::max(size, 0));
    std::vector<float> src(rgb, rgb + n * n * 3);
    if (mirror)
        for (size_t j = 0; j < n; ++j)
            for (size_t i = 0; i < n / 2; ++i)
                for (size_t c = 0; c < 3; ++c) std::swap(src[(j * n + i) * 3 + c], src[(j * n + n - 1 - i) * 3 + c]);
    std::vector<uint8_t> px(n * n * 4);
    rgbdEncode(src.data(), n * n, px.data());
    return encodePng(size, size, 4, 8, px.data());
}

nlohmann::ordered_json gltfImageBasedLight(const nlohmann::ordered_json& profile_data, int size, int levels,
                                           int first_image) {
    nlohmann::ordered_json light = profile_data;
    light["specularImageSize"] = size;
    nlohmann::ordered_json images = nlohmann::ordered_json::array();
    for (int k = 0; k < levels; ++k) {
        nlohmann::ordered_json faces = nlohmann::ordered_json::array();
        for (int f = 0; f < 6; ++f) faces.push_back(first_image + 6 * k + f);
        images.push_back(faces);
    }
    light["specularImages"] = images;
    return light;
}

Result<nlohmann::ordered_json> injectGltfLight(nlohmann::ordered_json doc, nlohmann::ordered_json light,
                                               const std::vector<std::string>& image_uris) {
    using J = nlohmann::ordered_json;
    if (!doc.is_object() || !doc.contains("asset") || !doc["asset"].is_object() ||
        !doc["asset"].value("version", std::string()).starts_with("2."))
        return invalid("not a glTF 2.0 document (no asset.version 2.x)");
    // Members are made first: inserting into an ordered_json moves the others.
    for (const char* key : {"images", "extensionsUsed", "scenes"})
        if (!doc.contains(key)) doc[key] = J::array();
    if (!doc.contains("extensions")) doc["extensions"] = J::object();
    J* images = &doc["images"];
    J* used = &doc["extensionsUsed"];
    J* scenes = &doc["scenes"];
    if (!images->is_array() || !used->is_array() || !scenes->is_array())
        return invalid("images, extensionsUsed or scenes is not an array");
    const int first = int(images->size());
    for (const std::string& uri : image_uris) images->push_back({{"uri", uri}, {"mimeType", "image/png"}});
    for (J& level : light["specularImages"])
        for (J& index : level) index = index.get<int>() + first;
    if (std::find(used->begin(), used->end(), J(kExtension)) == used->end()) used->push_back(kExtension);
    J& ext = doc["extensions"];
    if (!ext.is_object()) return invalid("extensions is not an object");
    if (!ext.contains(kExtension)) ext[kExtension] = {{"lights", J::array()}};
    if (!ext[kExtension].is_object() || !ext[kExtension].contains("lights") || !ext[kExtension]["lights"].is_array())
        return invalid(std::string(kExtension) + " has no lights array");
    J& lights = ext[kExtension]["lights"];
    lights.push_back(std::move(light));
    const bool made_scene = scenes->empty();
    if (made_scene) scenes->push_back(J::object());
    const J scene_index = doc.contains("scene") ? doc["scene"] : J(0);
    if (!scene_index.is_number_integer() || scene_index.get<long long>() < 0 ||
        scene_index.get<long long>() >= (long long)scenes->size())
        return invalid("the default scene index is out of range");
    J& scene = (*scenes)[size_t(scene_index.get<long long>())];
    if (!scene.is_object()) return invalid("a scene is not an object");
    if (!scene.contains("extensions")) scene["extensions"] = J::object();
    if (!scene["extensions"].is_object()) return invalid("a scene's extensions is not an object");
    scene["extensions"][kExtension] = {{"light", lights.size() - 1}};
    if (made_scene && !doc.contains("scene")) doc["scene"] = 0;
    return doc;
}

std::array<glm::dvec3, 9> babylonPolynomialFromHarmonics(const std::array<glm::dvec3, 9>& h) {
    // Babylon.js Maths/sphericalPolynomial updateFromHarmonics, constants as Babylon has them.
    std::array<glm::dvec3, 9> p;
    p[0] = -1.02333 * h[3];                                      // x  <- l11
    p[1] = -1.02333 * h[1];                                      // y  <- l1-1
    p[2] = 1.02333 * h[2];                                       // z  <- l10
    p[3] = 0.886277 * h[0] - 0.247708 * h[6] + 0.429043 * h[8];  // xx
    p[4] = 0.886277 * h[0] - 0.247708 * h[6] - 0.429043 * h[8];  // yy
    p[5] = 0.886277 * h[0] + 0.495417 * h[6];                    // zz
    p[6] = -0.858086 * h[5];                                     // yz <- l2-1
    p[7] = -0.858086 * h[7];                                     // zx <- l21
    p[8] = 0.858086 * h[4];                                      // xy <- l2-2
    for (glm::dvec3& v : p) v /= M_PI;
    return p;
}

Result<std::vector<uint8_t>> encodeBabylonEnv(int width, const std::vector<std::vector<uint8_t>>& pngs,
                                              const std::array<glm::dvec3, 9>& polynomial,
                                              double lod_generation_scale) {
    int levels = 1;
    while ((1 << (levels - 1)) < width) ++levels;
    if (width <= 0 || (1 << (levels - 1)) != width || pngs.size() != size_t(6) * levels)
        return makeError(ErrorCode::InvalidArgument, "a Babylon .env needs six images for each of the " +
                                                         std::to_string(levels) + " levels down to 1x1");
    using J = nlohmann::ordered_json;
    static const char* kNames[9] = {"x", "y", "z", "xx", "yy", "zz", "yz", "zx", "xy"};
    J irradiance = J::object();
    for (int i = 0; i < 9; ++i)
        irradiance[kNames[i]] = {polynomial[size_t(i)].x, polynomial[size_t(i)].y, polynomial[size_t(i)].z};
    J mipmaps = J::array();
    size_t position = 0;
    for (const auto& png : pngs) {
        mipmaps.push_back({{"length", png.size()}, {"position", position}});
        position += png.size();
    }
    const J header = {{"version", 2},
                      {"width", width},
                      {"imageType", "image/png"},
                      {"irradiance", irradiance},
                      {"specular", {{"mipmaps", mipmaps}, {"lodGenerationScale", lod_generation_scale}}}};
    const std::string text = header.dump();
    std::vector<uint8_t> out(kEnvMagic, kEnvMagic + 8);
    out.insert(out.end(), text.begin(), text.end());
    out.push_back(0);
    for (const auto& png : pngs) out.insert(out.end(), png.begin(), png.end());
    return out;
}

}  // namespace probe
