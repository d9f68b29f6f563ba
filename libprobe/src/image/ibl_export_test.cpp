// SPDX-License-Identifier: Apache-2.0
// RGBD (Babylon.js), the EXT_lights_image_based light and its merge into a scene, and the
// Babylon .env container (docs/specular.md#rgbd). The PNG path is checked end to end by the
// node tests (tests/js/ibl.test.mjs) with Babylon.js and glTF-Validator.
#include <probe/ibl_export.h>

#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

namespace probe {
namespace {

std::array<uint8_t, 4> encode1(float r, float g, float b) {
    const float c[3] = {r, g, b};
    std::array<uint8_t, 4> out{};
    rgbdEncode(c, 1, out.data());
    return out;
}

TEST(Rgbd, KnownCodes) {
    EXPECT_EQ(encode1(1, 1, 1), (std::array<uint8_t, 4>{255, 255, 255, 255}));
    EXPECT_EQ(encode1(0, 0, 0), (std::array<uint8_t, 4>{0, 0, 0, 255}));
    // D = 255 for max <= 1: plain gamma 1/2.2; 0.5^(1/2.2) * 255 = 186.07, 0.25^(1/2.2) * 255 = 135.8.
    EXPECT_EQ(encode1(0.5f, 0.25f, 0), (std::array<uint8_t, 4>{186, 136, 0, 255}));
    // max 2: D = floor(127.5)/255; max 10: floor(25.5) = 25.
    EXPECT_EQ(encode1(2, 1, 0.1f)[3], 127);
    EXPECT_EQ(encode1(10, 3, 0.01f)[3], 25);
    // At and beyond the range: D = 1/255, the channel saturates.
    EXPECT_EQ(encode1(255, 0, 0), (std::array<uint8_t, 4>{255, 0, 0, 1}));
    EXPECT_EQ(encode1(1000, 0, 0), (std::array<uint8_t, 4>{255, 0, 0, 1}));
    EXPECT_EQ(encode1(-1, 0.5f, 0)[0], 0);
}

// Decoding gives back every value up to the range within half a code step of its channel.
TEST(Rgbd, RoundTripWithinQuantisation) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> ex(-8.0, 7.99);
    for (int t = 0; t < 20000; ++t) {
        float c[3];
        for (float& v : c) v = float(std::exp2(ex(rng)));
        uint8_t q[4];
        float back[3];
        rgbdEncode(c, 1, q);
        rgbdDecode(q, 1, back);
        const double d = q[3] / 255.0;
        for (int k = 0; k < 3; ++k) {
            const double lo = std::pow(std::max(0.0, q[k] - 0.5) / 255.0, 2.2) / d;
            const double hi = std::pow(std::min(255.0, q[k] + 0.5) / 255.0, 2.2) / d;
            ASSERT_GE(c[k], lo * (1 - 1e-6)) << c[k];
            ASSERT_LE(c[k], hi * (1 + 1e-6)) << c[k];
            ASSERT_LE(std::abs(back[k] - c[k]), std::max(hi - back[k], back[k] - lo) * (1 + 1e-6));
        }
        // Above 1 the largest channel is scaled into (1 - m/255, 1] before the gamma: a relative
        // error of at most 2.2 * (0.5/255) / (1 - m/255)^(1/2.2) to first order (1% margin).
        const int m = c[0] >= c[1] && c[0] >= c[2] ? 0 : c[1] >= c[2] ? 1 : 2;
        const double rel = 1.01 * 2.2 * (0.5 / 255) / std::pow(1 - c[m] / 255.0, 1 / 2.2);
        if (c[m] >= 1) {
            ASSERT_LE(std::abs(back[m] - c[m]), rel * c[m]) << c[m];
        }
    }
}

TEST(GltfLight, LightAndInjection) {
    nlohmann::ordered_json data = {
        {"irradianceCoefficients", nlohmann::ordered_json::array()}, {"intensity", 1.0}, {"rotation", {0, 0, 0, 1}}};
    for (int i = 0; i < 9; ++i) data["irradianceCoefficients"].push_back({i, i, i});
    const auto light = gltfImageBasedLight(data, 64, 3, 0);
    EXPECT_EQ(light["specularImageSize"], 64);
    ASSERT_EQ(light["specularImages"].size(), 3u);
    EXPECT_EQ(light["specularImages"][2][5], 17);
    nlohmann::ordered_json scene = {{"asset", {{"version", "2.0"}}},
                                    {"scene", 1},
                                    {"scenes", {{{"nodes", {0}}}, {{"nodes", {0}}}}},
                                    {"nodes", {{{"name", "a"}}}},
                                    {"images", {{{"uri", "tex.png"}}}},
                                    {"extensionsUsed", {"KHR_materials_unlit"}}};
    std::vector<std::string> uris;
    for (int i = 0; i < 18; ++i) uris.push_back("s" + std::to_string(i) + ".png");
    auto out = injectGltfLight(scene, light, uris);
    ASSERT_TRUE(out.ok()) << out.error().message;
    const auto& d = *out;
    ASSERT_EQ(d["images"].size(), 19u);
    EXPECT_EQ(d["images"][1]["uri"], "s0.png");
    EXPECT_EQ(d["images"][1]["mimeType"], "image/png");
    EXPECT_EQ(d["extensionsUsed"], (nlohmann::ordered_json{"KHR_materials_unlit", "EXT_lights_image_based"}));
    const auto& l = d["extensions"]["EXT_lights_image_based"]["lights"];
    ASSERT_EQ(l.size(), 1u);
    EXPECT_EQ(l[0]["specularImages"][0][0], 1);  // shifted past the scene's own image
    EXPECT_EQ(l[0]["specularImages"][2][5], 18);
    EXPECT_FALSE(d["scenes"][0].contains("extensions"));
    EXPECT_EQ(d["scenes"][1]["extensions"]["EXT_lights_image_based"]["light"], 0);
    // A second injection appends a second light and does not repeat extensionsUsed.
    auto twice = injectGltfLight(d, light, uris);
    ASSERT_TRUE(twice.ok());
    EXPECT_EQ((*twice)["extensionsUsed"].size(), 2u);
    EXPECT_EQ((*twice)["scenes"][1]["extensions"]["EXT_lights_image_based"]["light"], 1);
    // No scenes: one is made and becomes the default.
    auto bare = injectGltfLight({{"asset", {{"version", "2.0"}}}}, light, uris);
    ASSERT_TRUE(bare.ok());
    EXPECT_EQ((*bare)["scene"], 0);
    EXPECT_EQ((*bare)["scenes"][0]["extensions"]["EXT_lights_image_based"]["light"], 0);
    // Not glTF 2.0, or a bad scene index.
    EXPECT_EQ(injectGltfLight({{"asset", {{"version", "1.0"}}}}, light, uris).error().code, ErrorCode::InputInvalid);
    EXPECT_FALSE(injectGltfLight(nlohmann::ordered_json::array(), light, uris).ok());
    scene["scene"] = 5;
    EXPECT_FALSE(injectGltfLight(scene, light, uris).ok());
    scene["scene"] = 0;
    scene["images"] = 3;
    EXPECT_FALSE(injectGltfLight(scene, light, uris).ok());
}

TEST(BabylonEnv, PolynomialAndContainer) {
    std::array<glm::dvec3, 9> h{};
    h[0] = glm::dvec3(M_PI);  // a constant: x, y, z, yz, zx, xy vanish; xx = yy = zz = 0.886277
    const auto p = babylonPolynomialFromHarmonics(h);
    EXPECT_DOUBLE_EQ(p[3].x, 0.886277);
    EXPECT_DOUBLE_EQ(p[5].z, 0.886277);
    EXPECT_EQ(p[0], glm::dvec3(0.0));
    std::vector<std::vector<uint8_t>> pngs;
    for (int i = 0; i < 18; ++i) pngs.push_back(std::vector<uint8_t>(size_t(i + 1), uint8_t(i)));
    auto env = encodeBabylonEnv(4, pngs, p, 0.8);
    ASSERT_TRUE(env.ok());
    const std::vector<uint8_t>& b = *env;
    const uint8_t magic[8] = {0x86, 0x16, 0x87, 0x96, 0xf6, 0xd6, 0x96, 0x36};
    EXPECT_EQ(std::memcmp(b.data(), magic, 8), 0);
    const size_t nul = std::string(b.begin(), b.end()).find('\0', 8);
    const auto header = nlohmann::json::parse(std::string(b.begin() + 8, b.begin() + long(nul)));
    EXPECT_EQ(header["version"], 2);
    EXPECT_EQ(header["width"], 4);
    EXPECT_EQ(header["specular"]["lodGenerationScale"], 0.8);
    ASSERT_EQ(header["specular"]["mipmaps"].size(), 18u);
    const auto& last = header["specular"]["mipmaps"][17];
    EXPECT_EQ(last["length"], 18);
    EXPECT_EQ(nul + 1 + last["position"].get<size_t>() + 18, b.size());
    EXPECT_EQ(b.back(), 17);
    pngs.pop_back();
    EXPECT_FALSE(encodeBabylonEnv(4, pngs, p, 0.8).ok());
}

}  // namespace
}  // namespace probe
