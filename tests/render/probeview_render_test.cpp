// SPDX-License-Identifier: Apache-2.0
// GL-vs-CPU tests of probeview's renderer (label `render`): what the GL shaders compute equals
// what the CPU computes from the same inputs.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <gtest/gtest.h>

#include <probe/image_io.h>
#include <probe/irradiance.h>
#include <probe/ktx2.h>
#include <probe/sh.h>
#include <probe/sun.h>

#include "osmesa_context.h"
#include "sh_lighting.h"
#include "sphere_render.h"

namespace probe::view {
namespace {

// Shared context for the whole binary: creating an llvmpipe context costs ~50 ms.
OsMesaContext* context() {
    static auto ctx = OsMesaContext::create();
    return ctx ? ctx->get() : nullptr;
}

#define REQUIRE_GL()                                                      \
    do {                                                                  \
        if (!context()) GTEST_SKIP() << "no OSMesa core-profile context"; \
    } while (0)

// Radiance SH coefficients of a lopsided sky (a bright region toward +X+Y over a dim ground),
// made up for the test; the matrices are built from them with the exact RH constants.
const glm::dvec3* testRadiance() {
    static const glm::dvec3 L[9] = {{2.0, 1.8, 1.5},   {0.9, 0.8, 0.7},     {-0.3, -0.2, -0.1},
                                    {0.6, 0.5, 0.4},   {0.25, 0.2, 0.15},   {-0.1, 0.05, 0.1},
                                    {0.12, 0.1, 0.08}, {0.07, -0.04, 0.02}, {-0.2, -0.15, -0.1}};
    return L;
}

ShLighting testLighting() {
    const double pi = std::numbers::pi;
    const glm::dvec3* L = testRadiance();
    // c1..c5 as products of A_l and the basis constants (docs/conventions.md#spherical-harmonics; 6-digit values
    // 0.429043 ...).
    const double c1 = (pi / 4.0) * std::sqrt(15.0 / (16.0 * pi));            // A2 * k22
    const double c2 = (2.0 * pi / 3.0) * std::sqrt(3.0 / (4.0 * pi)) / 2.0;  // halved: M[i][3] and M[3][i]
    const double c3 = (pi / 4.0) * 3.0 * std::sqrt(5.0 / (16.0 * pi));
    const double c4 = pi * 0.5 / std::sqrt(pi);
    const double c5 = (pi / 4.0) * std::sqrt(5.0 / (16.0 * pi));
    EXPECT_NEAR(c1, 0.429043, 1e-6);
    EXPECT_NEAR(c2, 0.511664, 1e-6);
    EXPECT_NEAR(c3, 0.743125, 2e-6);  // exactly 0.7431238683...: the paper's 6th digit is off by one
    EXPECT_NEAR(c4, 0.886227, 1e-6);
    EXPECT_NEAR(c5, 0.247708, 1e-6);
    ShLighting sh;
    for (int c = 0; c < 3; ++c) {
        // Index l(l+1)+m: 1 y, 2 z, 3 x, 4 xy, 5 yz, 6 (3z^2-1), 7 xz, 8 x^2-y^2.
        double m[4][4] = {{c1 * L[8][c], c1 * L[4][c], c1 * L[7][c], c2 * L[3][c]},
                          {c1 * L[4][c], -c1 * L[8][c], c1 * L[5][c], c2 * L[1][c]},
                          {c1 * L[7][c], c1 * L[5][c], c3 * L[6][c], c2 * L[2][c]},
                          {c2 * L[3][c], c2 * L[1][c], c2 * L[2][c], c4 * L[0][c] - c5 * L[6][c]}};
        for (int r = 0; r < 4; ++r)
            for (int k = 0; k < 4; ++k) sh.m[size_t(c)][k][r] = m[r][k];
    }
    const double a[3] = {pi, 2.0 * pi / 3.0, pi / 4.0};
    for (int i = 0; i < 9; ++i) sh.irradiance[size_t(i)] = L[i] * a[i == 0 ? 0 : i < 4 ? 1 : 2];
    sh.has_irradiance = true;
    return sh;
}

// The CPU oracles agree with each other (same radiance, two forms of E) and with libprobe's
// own matrices and SH irradiance (sh.h, irradiance.h): a check of the oracle.
TEST(ProbeviewRender, CpuMatricesEqualSh9) {
    ShLighting sh = testLighting();
    ShCoeffs radiance = ShCoeffs::zero(2);
    for (int i = 0; i < 9; ++i) radiance.rgb[size_t(i)] = testRadiance()[i];
    IrradianceMatrices lib = irradianceMatrices(radiance);
    for (int c = 0; c < 3; ++c)
        for (int col = 0; col < 4; ++col)
            for (int row = 0; row < 4; ++row) EXPECT_NEAR(lib.m[size_t(c)][col][row], sh.m[size_t(c)][col][row], 1e-12);
    for (int i = 0; i < 100; ++i) {
        double t = std::acos(1.0 - 2.0 * (i + 0.5) / 100.0), p = 2.39996323 * i;
        glm::dvec3 n(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
        glm::dvec3 a = evalLighting(sh, n), b = evalLightingSh9(sh, n), d = shIrradiance(radiance, n);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-12);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], d[c], 1e-12);
    }
}

TEST(ProbeviewRender, ContextIsCoreProfile) {
    REQUIRE_GL();
    EXPECT_NE(context()->version().find("Core Profile"), std::string::npos) << context()->version();
    int major = context()->version()[0] - '0', minor = context()->version()[2] - '0';
    EXPECT_GE(major * 10 + minor, 33);
}

// GL E(n) on a sphere: the shader writes its interpolated, normalised normal and E into RGBA32F
// targets; the CPU evaluates E at that very normal in double. Only the float arithmetic of the
// shader differs: a 4x4 quadric in float has a relative error of a few 1e-7 of max E.
TEST(ProbeviewRender, SphereIrradianceMatchesCpu) {
    REQUIRE_GL();
    constexpr double kTolRelMax = 1e-5;  // |dE| <= 1e-5 max E on every covered pixel
    constexpr int kSize = 256;
    ShLighting sh = testLighting();
    for (glm::dvec3 eye : {glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0)}) {
        glm::dvec3 up = std::abs(eye.y) > 0.5 ? glm::dvec3(0, 0, -1) : glm::dvec3(0, 1, 0);
        auto img = renderIrradianceSphere(sh, kSize, eye, up);
        ASSERT_TRUE(img.ok()) << img.error().message;
        double max_e = 0.0;
        long covered = 0, inside_disk = 0;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                size_t i = (size_t(y) * kSize + x) * 4;
                if (img->normal[i + 3] != 1.0f) continue;
                ++covered;
                glm::dvec3 n(img->normal[i], img->normal[i + 1], img->normal[i + 2]);
                max_e = std::max(max_e, glm::length(evalLighting(sh, n)));
                // The view direction sees the hemisphere facing the eye.
                EXPECT_GT(glm::dot(n, eye), -1e-3);
                double px = (x + 0.5) / kSize * 2 - 1, py = 1 - (y + 0.5) / kSize * 2;
                if (px * px + py * py < 0.98) ++inside_disk;
            }
        // The covered pixels are the disk: pi/4 of the square within the rim pixels.
        EXPECT_NEAR(double(covered) / (kSize * kSize), std::numbers::pi / 4, 0.01);
        double worst_m = 0.0, worst_9 = 0.0;
        for (size_t i = 0; i < img->normal.size(); i += 4) {
            if (img->normal[i + 3] != 1.0f) continue;
            glm::dvec3 n(img->normal[i], img->normal[i + 1], img->normal[i + 2]);
            glm::dvec3 e = evalLighting(sh, n), e9 = evalLightingSh9(sh, n);
            for (int c = 0; c < 3; ++c) {
                worst_m = std::max(worst_m, std::abs(double(img->e_matrices[i + size_t(c)]) - e[c]));
                worst_9 = std::max(worst_9, std::abs(double(img->e_sh9[i + size_t(c)]) - e9[c]));
            }
        }
        EXPECT_LE(worst_m, kTolRelMax * max_e) << "eye " << eye.x << "," << eye.y << "," << eye.z;
        EXPECT_LE(worst_9, kTolRelMax * max_e);
        RecordProperty("worst_rel_max_matrices", std::to_string(worst_m / max_e));
        std::printf("eye (%g,%g,%g): %ld covered, max |dE|/max E = %.3g (matrices), %.3g (9 coeffs)\n", eye.x, eye.y,
                    eye.z, covered, worst_m / max_e, worst_9 / max_e);
        EXPECT_GT(inside_disk, 0);
    }
}

}  // namespace
}  // namespace probe::view

// ---------------------------------------------------------------------------------------------
// Light-view depth and shadow masks against libprobe's CPU rasteriser and ray caster.

#include <filesystem>
#include <limits>
#include <set>

#include <probe/bvh.h>
#include <probe/gltf_scene.h>
#include <probe/shadow_bake.h>
#include <probe/shadow_raster.h>

#include "scene_render.h"
#include "shadow_set.h"

namespace probe::view {
namespace {

bool sameDepth(float a, float b, double rel) {
    if (std::isinf(a) || std::isinf(b)) return a == b;
    return std::abs(double(a) - double(b)) <= rel * std::max(std::abs(double(b)), 1e-30);
}

struct DepthCase {
    std::string name;
    std::string path;
    std::optional<SceneLight> cli_light;
};

std::string samplePath(const std::string& rel) { return std::string(PROBE_TEST_DATA_DIR) + "/" + rel; }
std::string sharedPath(const std::string& rel) { return std::string(PROBE_SHARED_DATA_DIR) + "/" + rel; }

// GL light-view depth (R32F from a perspective-correct varying) equals shadowbake's CPU depth:
// within 1e-5 relative on >= 99.9% of texels; every other texel is at a coverage edge, i.e.
// its GL value equals (1e-5) the CPU value of a texel within one texel of it.
void checkLightDepth(const DepthCase& c, int size) {
    auto scene = loadGltfScene(c.path);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    BakeOptions bo;
    bo.size = size;
    bo.cli_light = c.cli_light;
    auto lights = selectLights(*scene, bo);
    ASSERT_TRUE(lights.ok()) << lights.error().message;
    auto plans = planShadowMaps(*scene, *lights, bo);
    ASSERT_TRUE(plans.ok()) << plans.error().message;
    constexpr double kRel = 1e-5;  // float32 depth from two rasterisers
    constexpr double kMinAgreement =
        0.999;  // >= 99.9% of texels (docs/probeview.md#measured-accuracy-tests-label-render)
    long long total_finite = 0;
    const Bvh bvh = buildBvh(*scene);
    for (const MapPlan& p : *plans) {
        auto cpu = rasterizeDepth(*scene, p.raster);
        ASSERT_TRUE(cpu.ok()) << cpu.error().message;
        auto gl = renderLightDepth(*scene, shadowMapInfoFromPlan(p));
        ASSERT_TRUE(gl.ok()) << gl.error().message;
        const int w = p.raster.width, h = p.raster.height;
        long long agree = 0, edge = 0, bad = 0, finite = 0, ulp_floor = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                size_t i = size_t(y) * w + x;
                float g = (*gl)[i], r = (*cpu)[i];
                if (!std::isinf(r)) ++finite;
                if (sameDepth(g, r, kRel)) {
                    ++agree;
                    continue;
                }
                // Within one texel of an edge where the front surface changes: the ray-cast
                // oracle's front triangle (or miss) is not the same through all 9 texel
                // centres of the 3x3 neighbourhood. There the two rasterisers' coverage rules
                // (llvmpipe snaps to 1/256 px, libprobe does not) may pick different triangles.
                std::set<long long> ids;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        glm::dvec3 o, d;
                        texelRay(p.raster, std::clamp(x + dx, 0, w - 1), std::clamp(y + dy, 0, h - 1), o, d);
                        auto hit = intersectRay(bvh, *scene, o, d, 0.0, std::numeric_limits<double>::infinity());
                        ids.insert(hit ? (long long)hit->triangle : -1);
                    }
                bool near_edge = ids.size() > 1;
                // Near Z = 0 (a near plane fitted tightly to the scene) relative error is
                // ill-conditioned: GL interpolates the plane in float32, whose terms are of the
                // size of the depth range, so its absolute error floor is one float32 ulp of
                // `far` (2^-23 far). Counted separately and capped.
                const double kUlpFar = p.far_plane * std::ldexp(1.0, -23);
                if (!near_edge && !std::isinf(g) && !std::isinf(r) && std::abs(double(g) - double(r)) <= kUlpFar) {
                    ++ulp_floor;
                    continue;
                }
                if (!near_edge && bad < 5) {
                    std::printf("  texel (%d,%d): GL %.9g CPU %.9g; CPU 3x3:", x, y, g, r);
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
                            std::printf(" %.9g", (*cpu)[size_t(yy) * w + xx]);
                        }
                    std::printf("\n");
                }
                (near_edge ? edge : bad) += 1;
            }
        double frac = double(agree) / (double(w) * h);
        std::printf("%s map %s: %lld finite texels, agree %.5f%%, edge %lld, within 1 ulp(far) %lld, other %lld\n",
                    c.name.c_str(), std::filesystem::path(p.file).filename().c_str(), finite, 100 * frac, edge,
                    ulp_floor, bad);
        constexpr double kMaxUlpFloorFraction = 1e-3;  // these count against the 0.1% allowance
        EXPECT_LE(double(edge + ulp_floor), kMaxUlpFloorFraction * double(w) * h);
        total_finite += finite;
        EXPECT_GE(frac, kMinAgreement) << c.name << " " << p.file;
        EXPECT_EQ(bad, 0) << c.name << " " << p.file << ": texels that differ away from any edge";
    }
    EXPECT_GT(total_finite, 0) << "the maps see nothing: the test would be vacuous";
}

TEST(ProbeviewRender, LightDepthMatchesCpuSun) {
    REQUIRE_GL();
    checkLightDepth({"ground_box_sun", samplePath("ground_box_sun.gltf"), {}}, 512);
}

TEST(ProbeviewRender, LightDepthMatchesCpuSpot) {
    REQUIRE_GL();
    checkLightDepth({"ground_box_spot", samplePath("ground_box_spot.gltf"), {}}, 512);
}

TEST(ProbeviewRender, LightDepthMatchesCpuPointFaces) {
    REQUIRE_GL();
    checkLightDepth({"ground_box_point", samplePath("ground_box_point.gltf"), {}}, 256);
}

TEST(ProbeviewRender, LightDepthMatchesCpuRealSamples) {
    REQUIRE_GL();
    const std::string cubes = sharedPath("gltf/BevyLights/Cubes.glb");
    const std::string dof = sharedPath("gltf/BevyLights/DepthOfFieldExample.glb");
    if (!std::filesystem::exists(cubes) || !std::filesystem::exists(dof))
        GTEST_SKIP() << "shared data (BevyLights) absent";
    checkLightDepth({"BevyLights/Cubes (point)", cubes, {}}, 256);
    checkLightDepth({"BevyLights/DepthOfFieldExample (sun)", dof, {}}, 1024);
    const std::string engine = sharedPath("gltf/2CylinderEngine/glTF-Binary/2CylinderEngine.glb");
    if (std::filesystem::exists(engine))
        checkLightDepth(
            {"2CylinderEngine (spot)", engine, commandLineLight(LightKind::Spot, {0, 400, 300}, {0, -0.8, -0.6}, 0.6)},
            512);
}

// Shadow mask of a rendered view (hard filter, the bias of docs/shadowbake.md#depth-comparison-and-bias) against
// libprobe's ray-cast visibility from the same surface points: >= 99% of the lit-facing pixels agree.
void checkShadowMask(const std::string& gltf, int map_size) {
    auto scene = loadGltfScene(gltf);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    BakeOptions bo;
    bo.size = map_size;
    auto lights = selectLights(*scene, bo);
    ASSERT_TRUE(lights.ok()) << lights.error().message;
    auto plans = planShadowMaps(*scene, *lights, bo);
    ASSERT_TRUE(plans.ok()) << plans.error().message;
    ASSERT_EQ(lights->size(), 1u);
    Scene light_only;
    light_only.lights = *lights;
    ShadeLight l = sceneLights(light_only)[0];
    for (const MapPlan& p : *plans) {
        ShadowMapInfo m = shadowMapInfoFromPlan(p);
        auto z = rasterizeDepth(*scene, p.raster);
        ASSERT_TRUE(z.ok());
        m.z = std::move(*z);
        l.maps.push_back(std::move(m));
    }
    ShLighting sh = testLighting();
    ViewOptions vo;
    vo.width = 320;
    vo.height = 240;
    vo.filter = ShadowFilter::Hard;
    // From above, so the shadows on the ground are in view.
    auto cam = chooseCamera(*scene, "auto", vo.width, vo.height, glm::dvec3(0.3, 1.0, 0.2));
    ASSERT_TRUE(cam.ok());
    auto img = renderView(*scene, std::vector<glm::dvec3>(scene->materials.size(), glm::dvec3(0.8)), sh, {l}, *cam, vo);
    ASSERT_TRUE(img.ok()) << img.error().message;
    Bvh bvh = buildBvh(*scene);
    const double scale = glm::length(scene->bounds_max - scene->bounds_min);
    long long tested = 0, agree = 0, shadowed = 0;
    for (size_t i = 0; i < img->coverage.size(); ++i) {
        if (img->coverage[i] != 1.0f) continue;
        glm::dvec3 p(img->world[i * 3], img->world[i * 3 + 1], img->world[i * 3 + 2]);
        glm::dvec3 n(img->normal[i * 3], img->normal[i * 3 + 1], img->normal[i * 3 + 2]);
        glm::dvec3 to_light = l.type == probe::LightKind::Directional ? -l.direction : l.position - p;
        double dist =
            l.type == probe::LightKind::Directional ? std::numeric_limits<double>::infinity() : glm::length(to_light);
        glm::dvec3 dir = glm::normalize(to_light);
        if (glm::dot(n, dir) <= 0.05) continue;  // facing away or grazing: E_k ~ 0, V irrelevant
        if (l.type == probe::LightKind::Spot && glm::dot(-dir, l.direction) < std::cos(l.outer_cone))
            continue;  // outside the cone
        // Start the ray a little off the surface (float world positions from the G-buffer).
        glm::dvec3 o = p + n * (1e-4 * scale);
        bool ray_lit = !occluded(bvh, *scene, o, dir, 0.0, dist - 1e-4 * scale);
        bool map_lit = img->mask[i] >= 0.5f;
        ++tested;
        agree += ray_lit == map_lit;
        shadowed += !ray_lit;
    }
    constexpr double kMinAgreement = 0.99;  // docs/probeview.md#measured-accuracy-tests-label-render
    double frac = tested ? double(agree) / tested : 0.0;
    std::printf("%s: %lld lit-facing pixels, %lld in shadow by ray cast, agreement %.4f%%\n", gltf.c_str(), tested,
                shadowed, 100 * frac);
    EXPECT_GT(tested, 1000);
    EXPECT_GT(shadowed, 50) << "no shadow in view: the test would be vacuous";
    EXPECT_GE(frac, kMinAgreement);
}

TEST(ProbeviewRender, ShadowMaskMatchesRayCastSun) {
    REQUIRE_GL();
    checkShadowMask(samplePath("ground_box_sun.gltf"), 1024);
}

TEST(ProbeviewRender, ShadowMaskMatchesRayCastSpot) {
    REQUIRE_GL();
    checkShadowMask(samplePath("ground_box_spot.gltf"), 1024);
}

TEST(ProbeviewRender, ShadowMaskMatchesRayCastPoint) {
    REQUIRE_GL();
    checkShadowMask(samplePath("ground_box_point.gltf"), 512);
}

}  // namespace
}  // namespace probe::view

// ---------------------------------------------------------------------------------------------
// Reference-image regression on the linear EXR outputs (tests/regression/probeview_*): inputs
// are committed in src/ so only probeview is under test; compared with OpenImageIO's idiff
// (ImageBufAlgo::compare): fail above 1e-3 on more than 0.1% of the pixels. Update on purpose
// with PROBE_UPDATE_REFS=1 and look at the diff (idiff -o diff.exr -abs -scale 100).

#include "cli_runner.h"

namespace probe::view {
namespace {

void regression(const std::string& name, const std::string& args) {
    namespace fs = std::filesystem;
    if (!fs::exists(probe::test::tool("probeview"))) GTEST_SKIP() << "probeview not built";
    auto idiff = probe::test::run("command -v idiff");
    if (idiff.exit_code != 0) GTEST_SKIP() << "idiff (openimageio-tools) not installed";
    const std::string case_dir = std::string(PROBE_SOURCE_DIR) + "/tests/regression/" + name;
    const std::string out_dir = probe::test::scratchDir("regression_" + name);
    const std::string out = out_dir + "/out.exr", ref = case_dir + "/ref/out.exr";
    std::string cmd = "cd '" + case_dir + "/src' && LP_NUM_THREADS=2 '" + probe::test::tool("probeview") + "' " + args +
                      " -q -o '" + out + "'";
    auto r = probe::test::run(cmd);
    ASSERT_EQ(r.exit_code, 0) << cmd << "\n" << r.err;
    if (std::getenv("PROBE_UPDATE_REFS")) {
        fs::create_directories(case_dir + "/ref");
        fs::copy_file(out, ref, fs::copy_options::overwrite_existing);
        GTEST_SKIP() << "reference updated: " << ref;
    }
    ASSERT_TRUE(fs::exists(ref)) << "no reference " << ref << " (PROBE_UPDATE_REFS=1 creates it)";
    constexpr const char* kThresholds =
        "-fail 1e-3 -failpercent 0.1 -warn 2e-3 -warnpercent 0.1";  // docs/probeview.md#measured-accuracy-tests-label-render
    auto c = probe::test::run("idiff " + std::string(kThresholds) + " '" + ref + "' '" + out + "'");
    EXPECT_LE(c.exit_code, 1) << "idiff says the output differs from " << ref << ":\n" << c.out << c.err;
}

TEST(ProbeviewRegression, SampleSceneLinearExr) {
    REQUIRE_GL();
    regression("probeview_scene", "'" + std::string(PROBE_TEST_DATA_DIR) +
                                      "/ground_box_sun.gltf' --sh sky.json --shadows sun.json --filter pcf3 "
                                      "--camera auto --view-from -1,1.1,0.6 --size 320x180");
}

TEST(ProbeviewRegression, SheetLinearExr) {
    REQUIRE_GL();
    regression("probeview_sheet", "--sheet '" + std::string(PROBE_TEST_DATA_DIR) +
                                      "/sky_sun_latlong.exr' --sh sky.json --exact sky_exact.exr --panel 96");
}

}  // namespace
}  // namespace probe::view

// ---------------------------------------------------------------------------------------------
// glTF cameras: the orthographic camera of the Khronos `Cameras` sample sees the unit square,
// tilted by 45 degrees about X, as a 1 x cos(45 deg) rectangle; at ymag = 1 and 240 rows that is
// 120 x 84.85 pixels (x from the image aspect ratio, square pixels).

namespace probe::view {
namespace {

TEST(ProbeviewRender, OrthographicGltfCameraFraming) {
    REQUIRE_GL();
    const std::string path = std::string(PROBE_SHARED_DATA_DIR) + "/gltf/Cameras/glTF/Cameras.gltf";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data (Cameras) absent";
    auto scene = loadGltfScene(path);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    ViewOptions vo;
    vo.width = 320;
    vo.height = 240;
    auto cam = chooseCamera(*scene, "1", vo.width, vo.height);
    ASSERT_TRUE(cam.ok()) << cam.error().message;
    auto img = renderView(*scene, std::vector<glm::dvec3>(scene->materials.size(), glm::dvec3(1.0)), testLighting(), {},
                          *cam, vo);
    ASSERT_TRUE(img.ok()) << img.error().message;
    int x0 = vo.width, x1 = -1, y0 = vo.height, y1 = -1;
    long long covered = 0;
    for (int y = 0; y < vo.height; ++y)
        for (int x = 0; x < vo.width; ++x)
            if (img->coverage[size_t(y) * vo.width + x] == 1.0f) {
                ++covered;
                x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
            }
    // The square's rotation quaternion (-0.383, 0, 0, 0.92375) is 45.03 deg: cos = 0.7067.
    const double w = 120.0, h = 120.0 * 0.7067;
    EXPECT_NEAR(x1 - x0 + 1, w, 1.0);
    EXPECT_NEAR(y1 - y0 + 1, h, 1.0);
    EXPECT_NEAR(double(covered), w * h, w + h);  // +-half a pixel on each edge
    // Camera at (0.5, 0.5, 3): the square's left edge x = 0 is 0.5 left of the centre = 60 px.
    EXPECT_NEAR(x0, 160 - 60, 1.0);
}

}  // namespace
}  // namespace probe::view

// ---------------------------------------------------------------------------------------------
// Display transform: Khronos PBR Neutral + sRGB, the C++ used for PNG output against an analytic
// value, and shaders/tonemap.glsl against the C++.

#include "gl_util.h"
#include "image_out.h"

namespace probe::view {
namespace {

TEST(ProbeviewRender, PbrNeutralAnalytic) {
    // White 1.0: offset 0.04 -> peak 0.96 >= 0.76; new peak = 1 - 0.24^2 / (0.96 + 0.24 - 0.76).
    const double new_peak = 1.0 - 0.0576 / 0.44;
    glm::vec3 w = pbrNeutral(glm::vec3(1.0f));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(w[c], new_peak, 1e-6);
    // Below the compression start only the toe offset x - 6.25 x^2 (x < 0.08) is removed.
    glm::vec3 d = pbrNeutral(glm::vec3(0.5f, 0.3f, 0.05f));
    const double off = 0.05 - 6.25 * 0.05 * 0.05;
    EXPECT_NEAR(d.r, 0.5 - off, 1e-6);
    EXPECT_NEAR(d.g, 0.3 - off, 1e-6);
    EXPECT_NEAR(d.b, 0.05 - off, 1e-6);
    EXPECT_NEAR(srgbOetf(0.5f), 0.7353569830524495, 1e-6);  // 1.055 * 0.5^(1/2.4) - 0.055
    EXPECT_NEAR(srgbOetf(0.002f), 12.92 * 0.002, 1e-7);
}

TEST(ProbeviewRender, TonemapGlslMatchesCpu) {
    REQUIRE_GL();
    auto prog = GlProgram::build("fullscreen.vert", "tonemap_check.frag");
    ASSERT_TRUE(prog.ok()) << prog.error().message;
    constexpr int kW = 512, kH = 2;
    constexpr float kMax = 16.0f;
    GlTarget target(kW, kH, {GL_RGBA32F});
    target.clear({glm::vec4(0.0f)});
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    GLuint vao = 0;
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    prog->use();
    prog->set("u_max", kMax);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glDeleteVertexArrays(1, &vao);
    std::vector<float> px = target.read(0, 4, false);  // GL order: row 0 = v_uv.y < 0.5
    constexpr double kTol = 2e-6;                      // float32 pow/exp in the shader vs the C++ float code
    double worst = 0.0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            float v = (x + 0.5f) / kW * kMax;
            glm::vec3 c = y == 0 ? glm::vec3(v) : glm::vec3(v, 0.5f * v, 0.1f * v);
            glm::vec3 t = pbrNeutral(c);
            for (int k = 0; k < 3; ++k)
                worst = std::max(worst, std::abs(double(px[(size_t(y) * kW + x) * 4 + size_t(k)]) - srgbOetf(t[k])));
        }
    EXPECT_LE(worst, kTol);
    std::printf("tonemap GLSL vs C++: max |diff| %.3g\n", worst);
}

}  // namespace
}  // namespace probe::view

// ---------------------------------------------------------------------------------------------
// Base-colour textures and glTF normals (docs/probeview.md: baseColor = baseColorFactor × the sRGB-decoded
// baseColorTexture at TEXCOORD_n; n = the glTF's NORMAL). Scenes are written by the test: a
// quad in the z = 0 plane seen by an orthographic camera down −Z, image rows top = +Y.

#include <cstdint>
#include <cstdio>
#include <fstream>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

namespace probe::view {
namespace {

// A PNG built by hand (no encoder under test): 8-bit RGBA, one stored (uncompressed) deflate
// block, CRC-32 (PNG) and Adler-32 (zlib) computed here.
std::string tinyPng(int w, int h, const std::vector<std::uint8_t>& rgba) {
    auto crc32 = [](const std::string& s) {
        std::uint32_t c = 0xFFFFFFFFu;
        for (unsigned char b : s) {
            c ^= b;
            for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
        }
        return c ^ 0xFFFFFFFFu;
    };
    auto be32 = [](std::uint32_t v) {
        return std::string{char(v >> 24), char((v >> 16) & 255), char((v >> 8) & 255), char(v & 255)};
    };
    auto chunk = [&](const std::string& type, const std::string& data) {
        return be32(std::uint32_t(data.size())) + type + data + be32(crc32(type + data));
    };
    std::string raw;
    for (int y = 0; y < h; ++y) {
        raw += char(0);  // filter: none
        for (int x = 0; x < w * 4; ++x) raw += char(rgba[size_t(y * w * 4 + x)]);
    }
    std::uint32_t a = 1, b = 0;
    for (unsigned char c : raw) a = (a + c) % 65521u, b = (b + a) % 65521u;
    const std::uint16_t len = std::uint16_t(raw.size()), nlen = std::uint16_t(~len);
    std::string z = std::string{char(0x78),     char(0x01),       char(0x01),     char(len & 255),
                                char(len >> 8), char(nlen & 255), char(nlen >> 8)} +
                    raw + be32((b << 16) | a);
    std::string ihdr =
        be32(std::uint32_t(w)) + be32(std::uint32_t(h)) + std::string{char(8), char(6), char(0), char(0), char(0)};
    return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", z) + chunk("IEND", "");
}

std::string base64(const std::string& s) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < s.size(); i += 3) {
        std::uint32_t v = std::uint32_t(std::uint8_t(s[i])) << 16;
        if (i + 1 < s.size()) v |= std::uint32_t(std::uint8_t(s[i + 1])) << 8;
        if (i + 2 < s.size()) v |= std::uint32_t(std::uint8_t(s[i + 2]));
        out += k[(v >> 18) & 63];
        out += k[(v >> 12) & 63];
        out += i + 1 < s.size() ? k[(v >> 6) & 63] : '=';
        out += i + 2 < s.size() ? k[v & 63] : '=';
    }
    return out;
}

double srgbEncode(double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

std::string dataUri(const std::string& mime, const std::string& bytes) {
    return "data:" + mime + ";base64," + base64(bytes);
}

// IEC 61966-2-1 sRGB EOTF of an 8-bit code (the oracle for GL_SRGB8_ALPHA8 decoding).
double srgbDecode(int code) {
    double c = code / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// A quad (-1..1)² in z = 0, counter-clockwise seen from +Z, TEXCOORD_0 with v = 0 at the top
// (y = +1), optionally a constant NORMAL; one node with `scale`.
nlohmann::json quadGltf(const glm::dvec3& scale, const glm::dvec3* normal) {
    std::string buf;
    auto putf = [&](float f) { buf.append(reinterpret_cast<const char*>(&f), 4); };
    const float pos[4][3] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    const float uv[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    for (auto& p : pos)
        for (float f : p) putf(f);
    for (auto& t : uv)
        for (float f : t) putf(f);
    if (normal)
        for (int v = 0; v < 4; ++v)
            for (int c = 0; c < 3; ++c) putf(float((*normal)[c]));
    const std::uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    buf.append(reinterpret_cast<const char*>(idx), sizeof(idx));
    const size_t idx_off = buf.size() - sizeof(idx);
    nlohmann::json j;
    j["asset"] = {{"version", "2.0"}};
    j["scene"] = 0;
    j["scenes"] = {{{"nodes", {0}}}};
    j["nodes"] = {{{"mesh", 0}, {"scale", {scale.x, scale.y, scale.z}}}};
    nlohmann::json attrs = {{"POSITION", 0}, {"TEXCOORD_0", 1}};
    if (normal) attrs["NORMAL"] = 3;
    j["meshes"] = {{{"primitives", {{{"attributes", attrs}, {"indices", 2}, {"material", 0}}}}}};
    j["buffers"] = {{{"byteLength", buf.size()}, {"uri", dataUri("application/octet-stream", buf)}}};
    j["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                        {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 32}},
                        {{"buffer", 0}, {"byteOffset", idx_off}, {"byteLength", 12}}};
    if (normal) j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 80}, {"byteLength", 48}});
    j["accessors"] = {{{"bufferView", 0},
                       {"componentType", 5126},
                       {"count", 4},
                       {"type", "VEC3"},
                       {"min", {-1, -1, 0}},
                       {"max", {1, 1, 0}}},
                      {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
                      {{"bufferView", 2}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}};
    if (normal) j["accessors"].push_back({{"bufferView", 3}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}});
    j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}}}}};
    return j;
}

std::string writeJson(const std::string& name, const nlohmann::json& j) {
    const std::string path = probe::test::scratchDir("texture_normals") + "/" + name;
    std::ofstream(path) << j.dump();
    return path;
}

ViewCamera topCamera(double half) {
    ViewCamera c;
    c.view = glm::lookAt(glm::dvec3(0, 0, 2), glm::dvec3(0.0), glm::dvec3(0, 1, 0));
    c.projection = glm::ortho(-half, half, -half, half, 0.5, 4.0);
    return c;
}

std::vector<glm::dvec3> factors(const Scene& s) {
    std::vector<glm::dvec3> f;
    for (const SceneMaterial& m : s.materials) f.push_back(glm::dvec3(m.base_color));
    return f;
}

// Quadrants of a 2×2 sRGB texture × a baseColorFactor, white furnace (nᵀMn = π for every n,
// so L_out = baseColor). NEAREST magnification and CLAMP_TO_EDGE from the glTF sampler, so each
// quadrant is one texel; pixels within 2 of the centre lines are skipped (rasterisation).
TEST(ProbeviewRender, BaseColorTextureTimesFactorWhiteFurnace) {
    REQUIRE_GL();
    // texel row 0 = image top = v = 0 = the quad's top (y = +1)
    const std::vector<std::uint8_t> texels = {200, 30,  90,  255, 10, 128, 250, 255,   // top-left, top-right
                                              255, 255, 255, 255, 64, 0,   180, 255};  // bottom-left, bottom-right
    const glm::dvec3 factor(0.5, 0.8, 1.0);
    nlohmann::json j = quadGltf(glm::dvec3(1.0), nullptr);
    j["materials"][0]["pbrMetallicRoughness"] = {{"baseColorFactor", {factor.x, factor.y, factor.z, 1.0}},
                                                 {"baseColorTexture", {{"index", 0}, {"texCoord", 0}}}};
    j["textures"] = {{{"source", 0}, {"sampler", 0}}};
    j["samplers"] = {{{"magFilter", 9728}, {"minFilter", 9987}, {"wrapS", 33071}, {"wrapT", 33071}}};
    j["images"] = {{{"uri", dataUri("image/png", tinyPng(2, 2, texels))}}};
    auto scene = loadGltfScene(writeJson("texture_quad.gltf", j));
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    // The loader: an OPAQUE material keeps its texture, texture coordinates and RGBA8 bytes.
    ASSERT_EQ(scene->materials.size(), 2u);
    ASSERT_EQ(scene->materials[1].color_texture, 0);
    ASSERT_EQ(scene->color_textures.size(), 1u);
    EXPECT_EQ(scene->color_textures[0].rgba, texels);
    EXPECT_EQ(scene->color_textures[0].mag_filter, TextureFilter::Nearest);
    EXPECT_EQ(scene->materials[1].texture, -1);  // not MASK: no alpha texture for coverage
    for (const SceneTriangle& t : scene->triangles) EXPECT_GE(t.uv, 0);

    ShLighting furnace;
    for (int c = 0; c < 3; ++c) furnace.m[size_t(c)] = glm::dmat4(0.0), furnace.m[size_t(c)][3][3] = std::numbers::pi;
    ViewOptions vo;
    vo.width = vo.height = 64;
    auto img = renderView(*scene, factors(*scene), furnace, {}, topCamera(1.0), vo);
    ASSERT_TRUE(img.ok()) << img.error().message;
    // llvmpipe decodes GL_SRGB8_ALPHA8 with a polynomial approximation of the IEC curve (measured
    // up to 2.5% relative on dark codes, 7.5e-4 absolute), so the comparison is made where the
    // input is quantised: L/factor re-encoded to sRGB must lie within half an 8-bit code of the
    // texel. An undecoded (linear RGBA8) upload misses by > 20 codes, a wrong texel by > 40.
    constexpr double kHalfCode = 0.5;
    double max_code_err = 0.0, max_abs_err = 0.0;
    int checked = 0;
    for (int y = 0; y < vo.height; ++y)
        for (int x = 0; x < vo.width; ++x) {
            if (std::abs(x - 31.5) < 2.5 || std::abs(y - 31.5) < 2.5) continue;
            const int texel = (y < 32 ? 0 : 2) + (x < 32 ? 0 : 1);
            const size_t i = size_t(y) * vo.width + size_t(x);
            ASSERT_EQ(img->coverage[i], 1.0f);
            for (int c = 0; c < 3; ++c) {
                const int code = texels[size_t(texel * 4 + c)];
                const double got = img->radiance.rgb[i * 3 + size_t(c)];
                const double code_got = 255.0 * srgbEncode(got / factor[c]);
                max_code_err = std::max(max_code_err, std::abs(code_got - code));
                max_abs_err = std::max(max_abs_err, std::abs(got - factor[c] * srgbDecode(code)));
                EXPECT_NEAR(code_got, code, kHalfCode) << "pixel " << x << "," << y << " channel " << c << " L " << got;
            }
            ++checked;
        }
    EXPECT_EQ(checked, 60 * 60);  // 64² minus the 4 rows and 4 columns around each centre line
    std::printf("[ texture furnace ] %d pixels, max |L - factor*srgb(texel)| = %.3g, max sRGB code error %.3f\n",
                checked, max_abs_err, max_code_err);
}

// Normals: the quad's NORMAL attribute (1, 0, 1)/√2 differs from its face normal +Z. Lit by
// E(n) = 1 + 0.5·n_x (SH matrices with M[3][3] = 1, M[0][3] = M[3][0] = 0.25), a white quad
// shows L = E(n)/π at the attribute normal after the node's scale (sx, 1, 1): the inverse
// transpose gives n ∝ (1/sx, 0, 1); sx = −2 also mirrors (winding reversed, det < 0).
TEST(ProbeviewRender, GltfNormalsAreUsed) {
    REQUIRE_GL();
    ShLighting sh;
    for (int c = 0; c < 3; ++c) {
        sh.m[size_t(c)] = glm::dmat4(0.0);
        sh.m[size_t(c)][3][3] = 1.0;
        sh.m[size_t(c)][0][3] = sh.m[size_t(c)][3][0] = 0.25;
    }
    const glm::dvec3 attr = glm::normalize(glm::dvec3(1, 0, 1));
    for (double sx : {1.0, 2.0, -2.0}) {
        auto scene = loadGltfScene(writeJson("normal_quad.gltf", quadGltf(glm::dvec3(sx, 1, 1), &attr)));
        ASSERT_TRUE(scene.ok()) << scene.error().message;
        const glm::dvec3 n_world = glm::normalize(glm::dvec3(1.0 / sx, 0, 1));
        for (const SceneTriangle& t : scene->triangles) {
            ASSERT_GE(t.n, 0);
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(glm::length(scene->normals[size_t(t.n)][size_t(c)] - n_world), 0.0, 1e-7);
            // stored winding faces +Z (the camera) for every sx
            EXPECT_GT(glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]).z, 0.0);
        }
        ViewOptions vo;
        vo.width = vo.height = 32;
        auto img = renderView(*scene, std::vector<glm::dvec3>(scene->materials.size(), glm::dvec3(1.0)), sh, {},
                              topCamera(0.9), vo);
        ASSERT_TRUE(img.ok()) << img.error().message;
        const double want = (1.0 + 0.5 * n_world.x) / std::numbers::pi;
        const double face = 1.0 / std::numbers::pi;  // what the face normal would give
        ASSERT_GT(std::abs(want - face), 0.05);
        // float normals interpolated and renormalised: relative 1e-5 is ≈ 100 float ulps.
        constexpr double kTol = 1e-5;
        for (size_t i = 0; i < size_t(vo.width * vo.height); ++i) {
            ASSERT_EQ(img->coverage[i], 1.0f);
            EXPECT_NEAR(img->radiance.rgb[i * 3], want, kTol * want) << "sx " << sx << " pixel " << i;
        }
    }
}

}  // namespace
}  // namespace probe::view

// ---------------------------------------------------------------------------------------------
// The sheet with a sun (docs/probeview.md#the-sheet-with-a-sun): on the sample sky, the errors
// the note reports equal a CPU computation of them (analytic sphere normals at the pixel centres,
// E = n^T M n in double plus libprobe's sunIrradiance, the --exact map sampled bilinearly by an
// independent lat-long lookup, the epsilon of docs/conventions.md#errors-where-values-reach-zero),
// and SH + sun is closer to exact than SH alone.

namespace probe::view {
namespace {

// Bilinear lookup of a glTF lat-long image (docs/conventions.md) at unit direction d: u = 0.5 +
// atan2(z, x) / 2 pi, v = acos(y) / pi, wrapping in u, clamping in v.
glm::dvec3 latLongBilinear(const Image& img, const glm::dvec3& d) {
    const double pi = std::numbers::pi;
    const double u = 0.5 + std::atan2(d.z, d.x) / (2 * pi), v = std::acos(std::clamp(d.y, -1.0, 1.0)) / pi;
    const double fx = u * img.width - 0.5, fy = std::clamp(v * img.height - 0.5, 0.0, double(img.height - 1));
    const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    const double tx = fx - x0, ty = fy - y0;
    auto px = [&](int x, int y) {
        x = ((x % img.width) + img.width) % img.width;
        y = std::clamp(y, 0, img.height - 1);
        const size_t i = (size_t(y) * img.width + x) * 3;
        return glm::dvec3(img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]);
    };
    return (1 - ty) * ((1 - tx) * px(x0, y0) + tx * px(x0 + 1, y0)) +
           ty * ((1 - tx) * px(x0, y0 + 1) + tx * px(x0 + 1, y0 + 1));
}

double lum(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// "mean rel A, max rel B" numbers of the note, in order.
std::vector<double> noteNumbers(const std::string& note) {
    std::vector<double> v;
    for (size_t at = note.find("rel "); at != std::string::npos; at = note.find("rel ", at + 4))
        v.push_back(std::stod(note.substr(at + 4)));
    return v;
}

TEST(ProbeviewSheet, SunErrorsInTheNoteEqualCpu) {
    REQUIRE_GL();
    const std::string d = probe::test::scratchDir("sheet_sun");
    const std::string sky = std::string(PROBE_TEST_DATA_DIR) + "/sky_sun_latlong.exr";
    auto r = probe::test::run("'" + probe::test::tool("shproject") + "' '" + sky + "' --extract-sun -q -o '" + d +
                              "/sun.json' && '" + probe::test::tool("irradiance") + "' '" + sky +
                              "' --method exact --size 128x64 -q -o '" + d + "/exact.exr'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    constexpr int kPanel = 128;
    r = probe::test::run("LP_NUM_THREADS=2 '" + probe::test::tool("probeview") + "' --sheet '" + sky + "' --sh '" + d +
                         "/sun.json' --exact '" + d + "/exact.exr' --panel " + std::to_string(kPanel) + " -o '" + d +
                         "/sheet.exr'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_NE(r.err.find("SH + sun vs exact"), std::string::npos) << r.err;
    const std::vector<double> note = noteNumbers(r.err);
    ASSERT_EQ(note.size(), 4u) << r.err;

    auto sh = parseShLighting(probe::test::slurp(d + "/sun.json"), d + "/sun.json");
    ASSERT_TRUE(sh && sh->sun) << "the sample sky has a sun";
    auto exact = readImage(d + "/exact.exr");
    ASSERT_TRUE(exact);
    // eps: 1e-3 x the solid-angle-weighted mean luminance of the exact map.
    const double pi = std::numbers::pi;
    double sum = 0, omega = 0;
    for (int j = 0; j < exact->height; ++j) {
        const double w =
            (2 * pi / exact->width) * (std::cos(pi * j / exact->height) - std::cos(pi * (j + 1) / exact->height));
        for (int i = 0; i < exact->width; ++i) {
            const size_t k = (size_t(j) * exact->width + i) * 3;
            sum += w * std::abs(lum({exact->rgb[k], exact->rgb[k + 1], exact->rgb[k + 2]}));
            omega += w;
        }
    }
    const double eps = 1e-3 * sum / omega;
    double sum_alone = 0, sum_sun = 0, max_alone = 0, max_sun = 0;
    long long n = 0;
    for (int y = 0; y < kPanel; ++y)
        for (int x = 0; x < kPanel; ++x) {
            const double px = (x + 0.5) / kPanel * 2 - 1, py = 1 - (y + 0.5) / kPanel * 2;
            if (px * px + py * py >= 1.0) continue;
            const glm::dvec3 nrm(px, py, std::sqrt(1 - px * px - py * py));
            const glm::dvec3 e = evalLighting(*sh, nrm), s = sunIrradiance(*sh->sun, nrm);
            const double b = lum(latLongBilinear(*exact, nrm)), den = std::max(std::abs(b), eps);
            const double ra = std::abs(lum(e) - b) / den, rs = std::abs(lum(e + s) - b) / den;
            sum_alone += ra, sum_sun += rs, ++n;
            max_alone = std::max(max_alone, ra), max_sun = std::max(max_sun, rs);
        }
    // The note prints 6 significant digits; GL's normals are those of a 256 x 512 tessellation.
    EXPECT_NEAR(note[0], sum_alone / n, 1e-4 * note[0]);
    EXPECT_NEAR(note[1], max_alone, 1e-4 * note[1]);
    EXPECT_NEAR(note[2], sum_sun / n, 1e-4 * note[2]);
    EXPECT_NEAR(note[3], max_sun, 1e-4 * note[3]);
    EXPECT_LT(note[2], note[0]) << "SH + sun must be closer to exact than SH alone";
    EXPECT_LT(note[3], note[1]);
}

}  // namespace
}  // namespace probe::view

// ---------------------------------------------------------------------------------------------
// Split-sum IBL spheres (docs/probeview.md#split-sum-shading): GL through shaders/ibl_specular.glsl
// against a CPU evaluation of the same formula with a cube sampler written here from
// docs/conventions.md's face table (trilinear between levels, bilinear within a face, clamped at its
// edges), on `specular`'s own cube of the sample sky and its ggx table, at sample pixels.

#include "specular_sheet.h"

namespace probe::view {
namespace {

// Bilinear lookup in face f of level l at face coordinates (s, t) in [0, 1] (t = 0 the top row),
// clamped to the face (CLAMP_TO_EDGE, no seamless filtering).
glm::dvec3 faceBilinear(const KtxCubeLevel& l, int f, double s, double t) {
    const int n = l.size;
    const double fx = s * n - 0.5, fy = t * n - 0.5;
    const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    const double tx = fx - x0, ty = fy - y0;
    auto px = [&](int x, int y) {
        x = std::clamp(x, 0, n - 1), y = std::clamp(y, 0, n - 1);
        const size_t i = ((size_t(f) * n + y) * n + x) * 3;
        return glm::dvec3(l.rgb[i], l.rgb[i + 1], l.rgb[i + 2]);
    };
    return (1 - ty) * ((1 - tx) * px(x0, y0) + tx * px(x0 + 1, y0)) +
           ty * ((1 - tx) * px(x0, y0 + 1) + tx * px(x0 + 1, y0 + 1));
}

// Direction -> face and (s, t), inverting +X (1, -b, -a), -X (-1, -b, a), +Y (a, 1, b), -Y (a, -1, -b),
// +Z (a, -b, 1), -Z (-a, -b, -1) with a = 2s - 1, b = 2t - 1. `margin`: how far the direction is
// from the nearest face edge (|major| - |second largest|, over |major|).
glm::dvec3 cubeBilinear(const KtxCubeLevel& l, const glm::dvec3& d, double& margin) {
    const glm::dvec3 m = glm::abs(d);
    int f = 0;
    double a = 0, b = 0, ma = 0;
    if (m.x >= m.y && m.x >= m.z) {
        ma = m.x, f = d.x > 0 ? 0 : 1, a = (d.x > 0 ? -d.z : d.z) / ma, b = -d.y / ma;
        margin = (m.x - std::max(m.y, m.z)) / ma;
    } else if (m.y >= m.z) {
        ma = m.y, f = d.y > 0 ? 2 : 3, a = d.x / ma, b = (d.y > 0 ? d.z : -d.z) / ma;
        margin = (m.y - std::max(m.x, m.z)) / ma;
    } else {
        ma = m.z, f = d.z > 0 ? 4 : 5, a = (d.z > 0 ? d.x : -d.x) / ma, b = -d.y / ma;
        margin = (m.z - std::max(m.x, m.y)) / ma;
    }
    return faceBilinear(l, f, (a + 1) / 2, (b + 1) / 2);
}

// The split-sum radiance of docs/probeview.md#split-sum-shading at normal n, toward the viewer v.
glm::dvec3 cpuIblView(const KtxCube& cube, const Image& lut, const ShLighting* sh, const IblMaterial& m,
                      const glm::dvec3& n, const glm::dvec3& v, double& margin) {
    const glm::dvec3 base(m.base_color);
    const double nv = std::clamp(glm::dot(n, v), 0.0, 1.0);
    const glm::dvec3 r = 2.0 * glm::dot(n, v) * n - v;
    const int levels = int(cube.levels.size());
    const double lod = m.roughness * (levels - 1);
    const int l0 = int(std::floor(lod)), l1 = std::min(l0 + 1, levels - 1);
    double m0 = 0, m1 = 0;
    const glm::dvec3 pre =
        glm::mix(cubeBilinear(cube.levels[size_t(l0)], r, m0), cubeBilinear(cube.levels[size_t(l1)], r, m1), lod - l0);
    margin = std::min(m0, m1);
    // The table: u = n.v across, v = roughness down the rows (row 0 at t = 0), bilinear, clamped.
    const double fx = nv * lut.width - 0.5, fy = double(m.roughness) * lut.height - 0.5;
    const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    const double tx = fx - x0, ty = fy - y0;
    auto ab = [&](int x, int y) {
        x = std::clamp(x, 0, lut.width - 1), y = std::clamp(y, 0, lut.height - 1);
        const size_t i = (size_t(y) * lut.width + x) * 3;
        return glm::dvec2(lut.rgb[i], lut.rgb[i + 1]);
    };
    const glm::dvec2 AB = (1 - ty) * ((1 - tx) * ab(x0, y0) + tx * ab(x0 + 1, y0)) +
                          ty * ((1 - tx) * ab(x0, y0 + 1) + tx * ab(x0 + 1, y0 + 1));
    const glm::dvec3 f0 = glm::mix(glm::dvec3(0.04), base, double(m.metallic));
    glm::dvec3 l = pre * (f0 * AB.x + AB.y);
    if (sh) l += evalLighting(*sh, n) / std::numbers::pi * base * (1.0 - m.metallic);
    return l;
}

// The same seen along +Z (the sphere sheet's orthographic view).
glm::dvec3 cpuIbl(const KtxCube& cube, const Image& lut, const ShLighting* sh, const IblMaterial& m,
                  const glm::dvec3& n, double& margin) {
    return cpuIblView(cube, lut, sh, m, n, glm::dvec3(0, 0, 1), margin);
}

struct IblFixture {
    KtxCube cube;
    Image lut;
    ShLighting sh;
};

const IblFixture* iblFixture() {
    static std::optional<IblFixture> fx = []() -> std::optional<IblFixture> {
        const std::string d = probe::test::scratchDir("ibl_spheres");
        const std::string sky = std::string(PROBE_TEST_DATA_DIR) + "/sky_sun_latlong.exr";
        auto r = probe::test::run("'" + probe::test::tool("specular") + "' '" + sky + "' --size 64 -q -o '" + d +
                                  "/cube.ktx2' > /dev/null && '" + probe::test::tool("specular") + "' --lut '" + d +
                                  "/lut.exr' --lut-size 32 -q > /dev/null && '" + probe::test::tool("shproject") +
                                  "' '" + sky + "' -q -o '" + d + "/sh.json'");
        if (r.exit_code != 0) return std::nullopt;
        auto cube = readKtx2CubeFile(d + "/cube.ktx2");
        auto lut = readImage(d + "/lut.exr");
        auto sh = parseShLighting(probe::test::slurp(d + "/sh.json"), d + "/sh.json");
        if (!cube || !lut || !sh) return std::nullopt;
        return IblFixture{std::move(*cube), std::move(*lut), std::move(*sh)};
    }();
    return fx ? &*fx : nullptr;
}

TEST(ProbeviewIbl, SpheresMatchCpuSplitSum) {
    REQUIRE_GL();
    const IblFixture* fx = iblFixture();
    ASSERT_TRUE(fx) << "specular / shproject on the sample sky failed";
    ASSERT_EQ(fx->cube.levels.size(), 3u);  // 64 -> 16: roughness 0, 0.5, 1
    auto ibl = IblTextures::create(fx->cube.levels, fx->lut);
    ASSERT_TRUE(ibl);
    constexpr int kSize = 96;
    double worst = 0;
    std::string where;
    long long checked = 0, skipped = 0;
    for (float metallic : {0.0f, 1.0f})
        for (float rough : {0.0f, 0.3f, 0.5f, 0.85f, 1.0f})
            for (const ShLighting* sh : {static_cast<const ShLighting*>(nullptr), &fx->sh}) {
                const IblMaterial m{glm::vec3(0.95f, 0.90f, 0.80f), metallic, rough};
                auto gl = renderIblSphere(*ibl, sh, m, kSize);
                ASSERT_TRUE(gl) << gl.error().message;
                for (size_t i = 0; i < size_t(kSize) * kSize; i += 5) {
                    if (gl->normal[i * 4 + 3] != 1.0f) continue;
                    const glm::dvec3 n(gl->normal[i * 4], gl->normal[i * 4 + 1], gl->normal[i * 4 + 2]);
                    double margin = 0;
                    const glm::dvec3 cpu = cpuIbl(fx->cube, fx->lut, sh, m, n, margin);
                    if (margin < 1e-4) {  // the face choice is a tie: GL may pick the other face
                        ++skipped;
                        continue;
                    }
                    const double scale = std::max({cpu.r, cpu.g, cpu.b});
                    for (int c = 0; c < 3; ++c) {
                        const double rel = std::abs(gl->radiance[i * 4 + c] - cpu[c]) / scale;
                        if (rel > worst)
                            worst = rel, where = "pixel " + std::to_string(i) + " channel " + std::to_string(c) +
                                                 " metallic " + std::to_string(metallic) + " roughness " +
                                                 std::to_string(rough) + (sh ? " with SH" : "") + ": GL " +
                                                 std::to_string(gl->radiance[i * 4 + c]) + " CPU " +
                                                 std::to_string(cpu[c]);
                    }
                    ++checked;
                }
            }
    EXPECT_LE(worst, 1e-3) << where;
    EXPECT_GT(checked, 20 * 1000);
    EXPECT_LT(skipped, checked / 20);  // the image diagonals, where |n_x| = |n_y| exactly, give exact ties
    std::printf("IBL spheres: %lld pixels (%lld at face edges skipped), max relative difference %.3g\n", checked,
                skipped, worst);
}

// The scene's metallic-roughness materials: a quad (NORMAL (0.3, 0.2, 1) normalised, so that the
// reflection vectors sweep the cube) with metallicFactor / roughnessFactor from the glTF, seen by a
// perspective camera, against the same CPU evaluation with v = normalize(eye - p) from the
// G-buffer's world position and normal, and the glTF's own factors (not libprobe's reading of them).
TEST(ProbeviewIbl, SceneMaterialsMatchCpuSplitSum) {
    REQUIRE_GL();
    const IblFixture* fx = iblFixture();
    ASSERT_TRUE(fx) << "specular / shproject on the sample sky failed";
    auto ibl = IblTextures::create(fx->cube.levels, fx->lut);
    ASSERT_TRUE(ibl);
    const glm::dvec3 attr = glm::normalize(glm::dvec3(0.3, 0.2, 1.0));
    const glm::dvec3 eye(0.4, 0.3, 2.2);
    ViewCamera cam;
    cam.view = glm::lookAt(eye, glm::dvec3(0.0), glm::dvec3(0, 1, 0));
    cam.projection = glm::perspective(glm::radians(60.0), 1.0, 0.1, 10.0);
    double worst = 0;
    long long checked = 0;
    for (const auto& [metallic, rough] : {std::pair{1.0, 0.0}, {1.0, 0.35}, {0.0, 0.6}, {0.4, 1.0}}) {
        nlohmann::json j = quadGltf(glm::dvec3(1.0), &attr);
        j["materials"] = {
            {{"pbrMetallicRoughness",
              {{"baseColorFactor", {0.9, 0.6, 0.3, 1.0}}, {"metallicFactor", metallic}, {"roughnessFactor", rough}}}}};
        auto scene = loadGltfScene(writeJson("ibl_quad.gltf", j));
        ASSERT_TRUE(scene.ok()) << scene.error().message;
        ViewOptions vo;
        vo.width = vo.height = 64;
        vo.ibl = &*ibl;
        auto img = renderView(*scene, factors(*scene), fx->sh, {}, cam, vo);
        ASSERT_TRUE(img.ok()) << img.error().message;
        const IblMaterial m{glm::vec3(0.9f, 0.6f, 0.3f), float(metallic), float(rough)};
        for (size_t i = 0; i < size_t(vo.width * vo.height); ++i) {
            if (img->coverage[i] != 1.0f) continue;
            const glm::dvec3 p(img->world[i * 3], img->world[i * 3 + 1], img->world[i * 3 + 2]);
            const glm::dvec3 n(img->normal[i * 3], img->normal[i * 3 + 1], img->normal[i * 3 + 2]);
            double margin = 0;
            const glm::dvec3 cpu = cpuIblView(fx->cube, fx->lut, &fx->sh, m, n, glm::normalize(eye - p), margin);
            if (margin < 1e-4) continue;
            const double scale = std::max({cpu.r, cpu.g, cpu.b});
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(img->radiance.rgb[i * 3 + size_t(c)] - cpu[c]) / scale);
            ++checked;
        }
    }
    EXPECT_LE(worst, 1e-3);
    EXPECT_GT(checked, 4 * 1000);
    std::printf("IBL scene: %lld pixels, max relative difference %.3g\n", checked, worst);
}

}  // namespace
}  // namespace probe::view
