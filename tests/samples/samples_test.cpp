// SPDX-License-Identifier: Apache-2.0
// Checks the committed data_samples/ against the closed forms of data_samples/README.md. The
// closed forms are re-derived here from the README's parameters (not taken from the generator);
// solid angles come from probe::texelGeometry, pixels are read with OpenEXR directly.
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <ImfArray.h>
#include <ImfHeader.h>
#include <ImfRgbaFile.h>
#include <ImfStringAttribute.h>
#include <ImfInputFile.h>
#include <ImfFrameBuffer.h>
#include <gtest/gtest.h>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#ifdef PROBE_HAVE_TINYGLTF
#include <tiny_gltf.h>
#endif

#include <probe/envmap_layout.h>

#include "cli_runner.h"

namespace {

using probe::EnvLayout;
using probe::LatLongConvention;
using probe::Layout;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
const std::string kDir = PROBE_TEST_DATA_DIR;

// --- README parameters -------------------------------------------------------------------
const glm::dvec3 kHorizon(0.8, 0.9, 1.0), kZenith(0.2, 0.4, 1.0), kGround(0.1, 0.09, 0.08);
const glm::dvec3 kSunRadiance(10000.0, 9500.0, 8500.0);
constexpr double kSunHalfAngle = 1.0 * kDeg;
constexpr double kStudioBackground = 0.02;

glm::dvec3 elevationAzimuth(double el_deg, double az_deg) {
    const double el = el_deg * kDeg, az = az_deg * kDeg;
    return {std::cos(el) * std::cos(az), std::sin(el), std::cos(el) * std::sin(az)};
}
const glm::dvec3 kSunDir = elevationAzimuth(35.0, 20.0);

struct CapParams {
    glm::dvec3 centre;
    double half_angle;
    glm::dvec3 radiance;
};
const CapParams kKey{elevationAzimuth(30.0, -45.0), 12.0 * kDeg, {40.0, 32.0, 24.0}};
const CapParams kFill{elevationAzimuth(15.0, 160.0), 20.0 * kDeg, {6.0, 9.0, 14.0}};

// Closed forms (Funk-Hecke): a cap of half-angle a and radiance L holds L 2 pi (1 - cos a); the
// sky holds 2 pi ((H + Z)/2 + G).
glm::dvec3 capEnergy(const glm::dvec3& l, double a) { return l * (2 * kPi * (1 - std::cos(a))); }
glm::dvec3 skyEnergy() { return 2 * kPi * ((kHorizon + kZenith) / 2.0 + kGround); }

// Relative error of sum(L * Omega) against the closed form: the texels are area averages, so
// only the float32 storage (6e-8) and the generator's quadrature of the texels a rim crosses
// (leaves of 1/4096 texel) remain. Measured: 3e-7 (sky_sun latlong), 1.5e-6 (sky_sun hcross,
// whose 1.4-degree texels hold the 1-degree sun), <= 3.3e-8 (studio).
constexpr double kEnergyTol = 5e-6;

struct Env {
    EnvLayout layout;
    std::vector<glm::dvec3> rgb;
    std::string probe_layout, probe_convention;
};

Env readEnv(const std::string& name) {
    Env e;
    const std::string path = kDir + "/" + name;
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    if (auto* a = file.header().findTypedAttribute<Imf::StringAttribute>("probe:layout")) e.probe_layout = a->value();
    if (auto* a = file.header().findTypedAttribute<Imf::StringAttribute>("probe:latlongConvention")) {
        e.probe_convention = a->value();
    }
    std::vector<float> planes[3];
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        planes[c].resize(static_cast<size_t>(w) * h);
        fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(planes[c].data() - dw.min.x - dw.min.y * w),
                                       sizeof(float), sizeof(float) * w));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    e.rgb.resize(static_cast<size_t>(w) * h);
    for (size_t p = 0; p < e.rgb.size(); ++p) e.rgb[p] = {planes[0][p], planes[1][p], planes[2][p]};
    auto layout = probe::parseLayout(e.probe_layout);
    e.layout = {layout.value_or(Layout::LatLong), LatLongConvention::Gltf, w, h};
    return e;
}

glm::dvec3 energy(const Env& e) {
    glm::dvec3 sum(0.0);
    for (int j = 0; j < e.layout.height; ++j) {
        for (int i = 0; i < e.layout.width; ++i) {
            sum += e.rgb[static_cast<size_t>(j) * e.layout.width + i] *
                   probe::texelGeometry(e.layout, 0, i, j).solid_angle;
        }
    }
    return sum;
}

void expectRel(const glm::dvec3& got, const glm::dvec3& want, double tol, const std::string& what) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c] / want[c], 1.0, tol) << what << " channel " << c;
}

struct FileCase {
    const char* name;
    const char* layout;
    int width, height;
};
constexpr FileCase kFiles[] = {
    {"sky_sun_latlong.exr", "latlong", 256, 128}, {"sky_sun_hcross.exr", "hcross", 256, 192},
    {"studio_latlong.exr", "latlong", 256, 128},  {"studio_vcross.exr", "vcross", 192, 256},
    {"furnace_latlong.exr", "latlong", 64, 32},   {"furnace_hcross.exr", "hcross", 64, 48},
    {"sky_sun_angular.exr", "angular", 256, 256},
};

TEST(DataSamples, ShapesAttributesAndSizes) {
    for (const FileCase& f : kFiles) {
        const Env e = readEnv(f.name);
        EXPECT_EQ(e.layout.width, f.width) << f.name;
        EXPECT_EQ(e.layout.height, f.height) << f.name;
        EXPECT_EQ(e.probe_layout, f.layout) << f.name;
        EXPECT_EQ(e.probe_convention, "gltf") << f.name;
        EXPECT_TRUE(probe::validateLayout(e.layout).ok()) << f.name;
    }
    for (const auto& entry : std::filesystem::directory_iterator(kDir)) {
        EXPECT_LE(std::filesystem::file_size(entry.path()), 1u << 20) << entry.path();  // <= 1 MB each
    }
}

TEST(DataSamples, FurnaceIsExactlyOne) {
    for (const char* name : {"furnace_latlong.exr", "furnace_hcross.exr"}) {
        const Env e = readEnv(name);
        for (int j = 0; j < e.layout.height; ++j) {
            for (int i = 0; i < e.layout.width; ++i) {
                const glm::dvec3 v = e.rgb[static_cast<size_t>(j) * e.layout.width + i];
                const double expected = probe::texelGeometry(e.layout, 0, i, j).solid_angle > 0 ? 1.0 : 0.0;
                ASSERT_EQ(v, glm::dvec3(expected)) << name << " texel " << i << "," << j;
            }
        }
        // L00 = Y00 * sum(L Omega) = 4 pi / (2 sqrt(pi)) = 2 sqrt(pi); the solid angles sum to 4 pi.
        const glm::dvec3 l00 = energy(e) / (2 * std::sqrt(kPi));
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(l00[c], 2 * std::sqrt(kPi), 1e-12) << name;
    }
}

TEST(DataSamples, SkySunEnergyMatchesClosedForm) {
    const glm::dvec3 want = skyEnergy() + capEnergy(kSunRadiance, kSunHalfAngle);
    expectRel(energy(readEnv("sky_sun_latlong.exr")), want, kEnergyTol, "latlong");
    expectRel(energy(readEnv("sky_sun_hcross.exr")), want, kEnergyTol, "hcross");
    expectRel(energy(readEnv("sky_sun_angular.exr")), want, kEnergyTol, "angular");
}

TEST(DataSamples, StudioEnergyMatchesClosedForm) {
    const glm::dvec3 want = glm::dvec3(4 * kPi * kStudioBackground) + capEnergy(kKey.radiance, kKey.half_angle) +
                            capEnergy(kFill.radiance, kFill.half_angle);
    expectRel(energy(readEnv("studio_latlong.exr")), want, kEnergyTol, "latlong");
    expectRel(energy(readEnv("studio_vcross.exr")), want, kEnergyTol, "vcross");
}

// First moment M = integral of L(w) w dw (SH band 1 is sqrt(3/(4 pi)) (M_y, M_z, M_x)) of a
// gltf lat-long map, integrating each texel's value exactly over its theta x phi cell, as the
// exact-cell projection of docs/conventions.md#spherical-harmonics does. Closed forms: the sky gives
// y-hat 2 pi (H/2 + (Z - H)/3 - G/2), a cap L pi sin^2(a) times its centre.
glm::dmat3 latlongFirstMoment(const Env& e) {
    glm::dmat3 m(0.0);  // column c = moment of channel c
    const int w = e.layout.width, h = e.layout.height;
    for (int j = 0; j < h; ++j) {
        const double t0 = kPi * j / h, t1 = kPi * (j + 1) / h;
        const double s_theta = (t1 - t0) / 2 - (std::sin(2 * t1) - std::sin(2 * t0)) / 4;        // int sin^2
        const double c_theta = (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0)) / 2;  // int cos sin
        for (int i = 0; i < w; ++i) {
            const double p0 = 2 * kPi * (double(i) / w - 0.5), p1 = 2 * kPi * (double(i + 1) / w - 0.5);
            const glm::dvec3 cell(s_theta * (std::sin(p1) - std::sin(p0)), c_theta * (p1 - p0),
                                  s_theta * (std::cos(p0) - std::cos(p1)));
            const glm::dvec3 l = e.rgb[static_cast<size_t>(j) * w + i];
            for (int c = 0; c < 3; ++c) m[c] += l[c] * cell;
        }
    }
    return m;
}

// Band 1 of a piecewise-constant map is not exact: within each texel a rim crosses, the light's
// position is lost (the centroid moves by the 0.05 degrees of LightsSitWhereTheReadmeSays).
// Measured: 8.3e-4 relative to |M| (sky_sun, dominated by the 1-degree sun), 9.3e-5 (studio); a
// light misplaced by one texel (1.4 degrees) would give 2.4e-2.
constexpr double kFirstMomentTol = 2e-3;

TEST(DataSamples, LatLongFirstMomentMatchesClosedForm) {
    struct Case {
        const char* name;
        glm::dvec3 sky_y;  // sky's moment along +Y per channel
        std::vector<CapParams> caps;
    };
    const glm::dvec3 sky_y = 2 * kPi * (kHorizon / 2.0 + (kZenith - kHorizon) / 3.0 - kGround / 2.0);
    const Case cases[] = {{"sky_sun_latlong.exr", sky_y, {CapParams{kSunDir, kSunHalfAngle, kSunRadiance}}},
                          {"studio_latlong.exr", glm::dvec3(0.0), {kKey, kFill}}};
    for (const Case& k : cases) {
        const glm::dmat3 got = latlongFirstMoment(readEnv(k.name));
        for (int c = 0; c < 3; ++c) {
            glm::dvec3 want(0.0, k.sky_y[c], 0.0);
            for (const CapParams& cap : k.caps)
                want += cap.centre * (cap.radiance[c] * kPi * std::pow(std::sin(cap.half_angle), 2));
            EXPECT_LT(glm::length(got[c] - want) / glm::length(want), kFirstMomentTol) << k.name << " channel " << c;
        }
    }
}

// The energy-weighted centroid of the texels inside the lights' rims points at the light: a
// misplaced light (wrong azimuth sign, wrong face orientation) misses by degrees; a correct one
// by well under a texel (1.4 degrees) because texels are area averages. Measured: 0.051 and
// 0.055 degrees for the 1-degree sun (texel-centre quantisation), <= 0.0016 for the studio lights.
constexpr double kCentroidTolDeg = 0.1;

glm::dvec3 brightCentroid(const Env& e, const glm::dvec3& near_dir, double radius) {
    glm::dvec3 sum(0.0);
    for (int j = 0; j < e.layout.height; ++j) {
        for (int i = 0; i < e.layout.width; ++i) {
            const auto g = probe::texelGeometry(e.layout, 0, i, j);
            if (g.solid_angle <= 0 || glm::dot(g.dir, near_dir) < std::cos(radius)) continue;
            // Remove the background so only the cap's share weighs.
            const double excess = e.rgb[static_cast<size_t>(j) * e.layout.width + i].r - kStudioBackground;
            sum += g.dir * (excess * g.solid_angle);
        }
    }
    return glm::normalize(sum);
}

TEST(DataSamples, LightsSitWhereTheReadmeSays) {
    for (const char* name : {"studio_latlong.exr", "studio_vcross.exr"}) {
        const Env e = readEnv(name);
        for (const CapParams& cap : {kKey, kFill}) {
            const glm::dvec3 c = brightCentroid(e, cap.centre, cap.half_angle + 3 * kDeg);
            const double angle_deg = std::acos(std::min(1.0, glm::dot(c, cap.centre))) / kDeg;
            EXPECT_LT(angle_deg, kCentroidTolDeg) << name;
        }
    }
    for (const char* name : {"sky_sun_latlong.exr", "sky_sun_hcross.exr"}) {
        const Env e = readEnv(name);
        glm::dvec3 sum(0.0);
        for (int j = 0; j < e.layout.height; ++j) {
            for (int i = 0; i < e.layout.width; ++i) {
                const auto g = probe::texelGeometry(e.layout, 0, i, j);
                const double r = e.rgb[static_cast<size_t>(j) * e.layout.width + i].r;
                if (g.solid_angle > 0 && r > 5.0) sum += g.dir * ((r - 1.0) * g.solid_angle);  // sky < 1 there
            }
        }
        const double angle_deg = std::acos(std::min(1.0, glm::dot(glm::normalize(sum), kSunDir))) / kDeg;
        EXPECT_LT(angle_deg, kCentroidTolDeg) << name;
    }
}

// --- end to end: shproject against the README's closed-form SH ---------------------------

// Real SH, no Condon-Shortley phase, index l(l+1)+m (docs/conventions.md#spherical-harmonics), bands 0..2.
std::array<double, 9> shBasis(const glm::dvec3& d) {
    const double k0 = 0.5 / std::sqrt(kPi), k1 = std::sqrt(3 / (4 * kPi)), k2 = 0.5 * std::sqrt(15 / kPi);
    const double k20 = 0.25 * std::sqrt(5 / kPi), k22 = 0.25 * std::sqrt(15 / kPi);
    return {k0,
            k1 * d.y,
            k1 * d.z,
            k1 * d.x,
            k2 * d.x * d.y,
            k2 * d.y * d.z,
            k20 * (3 * d.z * d.z - 1),
            k2 * d.x * d.z,
            k22 * (d.x * d.x - d.y * d.y)};
}
constexpr int kBand[9] = {0, 1, 1, 1, 2, 2, 2, 2, 2};

// Funk-Hecke: g(d . a) projects to 2 pi Y_lm(a) int g P_l. Caps: int P_0..2 over [cos a, 1] =
// 1 - cos a, sin^2 a / 2, cos a sin^2 a / 2. Sky (axis +Y): (H+Z)/2 + G, H/2 + (Z-H)/3 - G/2, (Z-H)/8.
std::array<glm::dvec3, 9> closedFormSh(bool with_sky, glm::dvec3 background, const std::vector<CapParams>& caps) {
    std::array<glm::dvec3, 9> out{};
    const auto y_up = shBasis({0, 1, 0});
    for (int i = 0; i < 9; ++i) {
        const glm::dvec3 sky_k[3] = {(kHorizon + kZenith) / 2.0 + kGround,
                                     kHorizon / 2.0 + (kZenith - kHorizon) / 3.0 - kGround / 2.0,
                                     (kZenith - kHorizon) / 8.0};
        if (with_sky) out[i] += 2 * kPi * y_up[i] * sky_k[kBand[i]];
        if (i == 0) out[i] += 2 * kPi * y_up[0] * 2.0 * background;  // constant: int_{-1}^{1} P_0 = 2
        for (const CapParams& cap : caps) {
            const double c = std::cos(cap.half_angle), s2 = std::sin(cap.half_angle) * std::sin(cap.half_angle);
            const double k[3] = {1 - c, s2 / 2, c * s2 / 2};
            out[i] += 2 * kPi * shBasis(cap.centre)[i] * k[kBand[i]] * cap.radiance;
        }
    }
    return out;
}

// L00 is exact for area-averaged texels up to float32 and the rim quadrature (see kEnergyTol);
// bands 1-2 lose the lights' position inside the texels their rims cross. Measured relative to
// the largest coefficient: 1.5e-3 (sky_sun latlong), 1.6e-3 (hcross), 2.8e-4 (studio).
constexpr double kShL00Tol = kEnergyTol;
constexpr double kShSunBandsTol = 3e-3;
constexpr double kShStudioBandsTol = 6e-4;

TEST(DataSamples, ShprojectReproducesTheClosedForms) {
    const std::string shproject = probe::test::tool("shproject");
    if (!std::filesystem::exists(shproject)) GTEST_SKIP() << "shproject not built";
    struct Case {
        const char* file;
        std::array<glm::dvec3, 9> want;
        double bands_tol;
    };
    const auto sky = closedFormSh(true, glm::dvec3(0.0), {CapParams{kSunDir, kSunHalfAngle, kSunRadiance}});
    const auto studio = closedFormSh(false, glm::dvec3(kStudioBackground), {kKey, kFill});
    const Case cases[] = {{"sky_sun_latlong.exr", sky, kShSunBandsTol},
                          {"sky_sun_hcross.exr", sky, kShSunBandsTol},
                          {"studio_latlong.exr", studio, kShStudioBandsTol},
                          {"studio_vcross.exr", studio, kShStudioBandsTol}};
    for (const Case& k : cases) {
        const auto r = probe::test::run(shproject + " -q " + kDir + "/" + k.file);
        ASSERT_EQ(r.exit_code, 0) << k.file << ": " << r.err;
        const auto json = nlohmann::json::parse(r.out);
        const auto& rad = json.at("radiance");
        ASSERT_EQ(rad.size(), 9u);
        double largest = 0.0;
        for (const auto& v : k.want) largest = std::max({largest, std::abs(v.x), std::abs(v.y), std::abs(v.z)});
        for (int i = 0; i < 9; ++i) {
            for (int c = 0; c < 3; ++c) {
                const double got = rad[i][c].get<double>(), want = k.want[i][c];
                if (i == 0) {
                    EXPECT_NEAR(got / want, 1.0, kShL00Tol) << k.file << " L00 channel " << c;
                } else {
                    EXPECT_NEAR(got, want, k.bands_tol * largest) << k.file << " coefficient " << i << " channel " << c;
                }
            }
        }
    }
}

// --- glTF scenes --------------------------------------------------------------------------

nlohmann::json readJson(const std::string& name) {
    std::ifstream f(kDir + "/" + name);
    return nlohmann::json::parse(f);
}

glm::dvec3 nodeForward(const nlohmann::json& node) {
    const auto& r = node.at("rotation");
    const glm::dquat q(r[3].get<double>(), r[0].get<double>(), r[1].get<double>(), r[2].get<double>());
    return q * glm::dvec3(0.0, 0.0, -1.0);
}

TEST(DataSamples, GltfScenesHaveTheStatedLights) {
    const auto sun = readJson("ground_box_sun.gltf");
    EXPECT_EQ(sun["extensionsUsed"][0], "KHR_lights_punctual");
    EXPECT_EQ(sun["extensions"]["KHR_lights_punctual"]["lights"][0]["type"], "directional");
    const glm::dvec3 d = nodeForward(sun["nodes"][3]);
    EXPECT_NEAR(d.y, -std::sin(45.0 * kDeg), 1e-12);  // pointing down at 45 degrees
    EXPECT_NEAR(d.x, -std::sin(30.0 * kDeg) * std::cos(45.0 * kDeg), 1e-12);
    EXPECT_NEAR(d.z, -std::cos(30.0 * kDeg) * std::cos(45.0 * kDeg), 1e-12);

    const auto spot = readJson("ground_box_spot.gltf");
    EXPECT_EQ(spot["extensions"]["KHR_lights_punctual"]["lights"][0]["type"], "spot");
    const glm::dvec3 aim = glm::normalize(glm::dvec3(0, 0.5, 0) - glm::dvec3(2.5, 4.0, 2.5));
    EXPECT_NEAR(glm::dot(nodeForward(spot["nodes"][3]), aim), 1.0, 1e-12);  // aimed at the box centre

    const auto point = readJson("ground_box_point.gltf");
    EXPECT_EQ(point["extensions"]["KHR_lights_punctual"]["lights"][0]["type"], "point");
    EXPECT_EQ(point["buffers"][0]["uri"].get<std::string>().rfind("data:application/octet-stream;base64,", 0), 0u);

    const auto none = readJson("no_lights.gltf");
    EXPECT_FALSE(none.contains("extensionsUsed"));
    EXPECT_FALSE(none.contains("extensions"));
    for (const auto& node : none["nodes"]) EXPECT_FALSE(node.contains("extensions"));
}

#ifdef PROBE_HAVE_TINYGLTF
TEST(DataSamples, GltfScenesLoadInTinyGltfWithTheStatedGeometry) {
    for (const char* name :
         {"ground_box_sun.gltf", "ground_box_spot.gltf", "ground_box_point.gltf", "no_lights.gltf"}) {
        tinygltf::Model model;
        tinygltf::TinyGLTF loader;
        std::string err, warn;
        ASSERT_TRUE(loader.LoadASCIIFromFile(&model, &err, &warn, kDir + "/" + name)) << name << ": " << err;
        EXPECT_TRUE(err.empty()) << err;
        EXPECT_TRUE(warn.empty()) << warn;
        ASSERT_EQ(model.meshes.size(), 2u);
        // Ground: 4 vertices spanning x, z in [-5, 5] at y = 0; box: 24 vertices in [-0.5, 0.5]^3.
        const auto& gpos = model.accessors[model.meshes[0].primitives[0].attributes.at("POSITION")];
        EXPECT_EQ(gpos.count, 4u);
        EXPECT_EQ(gpos.minValues, (std::vector<double>{-5, 0, -5}));
        EXPECT_EQ(gpos.maxValues, (std::vector<double>{5, 0, 5}));
        const auto& bpos = model.accessors[model.meshes[1].primitives[0].attributes.at("POSITION")];
        EXPECT_EQ(bpos.count, 24u);
        EXPECT_EQ(bpos.minValues, (std::vector<double>{-0.5, -0.5, -0.5}));
        EXPECT_EQ(model.accessors[model.meshes[1].primitives[0].indices].count, 36u);
        // Triangles wind counter-clockwise seen from outside: the geometric normal of every box
        // triangle agrees with its stored normal.
        const auto& prim = model.meshes[1].primitives[0];
        const auto& nacc = model.accessors[prim.attributes.at("NORMAL")];
        const auto& iacc = model.accessors[prim.indices];
        auto data = [&](const tinygltf::Accessor& a) {
            const auto& v = model.bufferViews[a.bufferView];
            return model.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset;
        };
        const auto* p = reinterpret_cast<const float*>(data(bpos));
        const auto* n = reinterpret_cast<const float*>(data(nacc));
        const auto* idx = reinterpret_cast<const std::uint16_t*>(data(iacc));
        for (int t = 0; t < 12; ++t) {
            glm::vec3 v[3];
            for (int k = 0; k < 3; ++k)
                v[k] = {p[3 * idx[3 * t + k]], p[3 * idx[3 * t + k] + 1], p[3 * idx[3 * t + k] + 2]};
            const glm::vec3 geo = glm::cross(v[1] - v[0], v[2] - v[0]);
            const glm::vec3 stored(n[3 * idx[3 * t]], n[3 * idx[3 * t] + 1], n[3 * idx[3 * t] + 2]);
            EXPECT_GT(glm::dot(geo, stored), 0.0f) << name << " triangle " << t;
        }
    }
}
#endif

}  // namespace
