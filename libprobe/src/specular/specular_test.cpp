// SPDX-License-Identifier: Apache-2.0
// Specular prefilter: white furnace, an independent brute-force oracle over the source texels,
// the GGX lobe of a single bright texel, a linear environment in closed form (lat-long and cube
// inputs), rotation against a rotated input, determinism and option errors.
#include <probe/specular.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace probe {
namespace {

constexpr double kPi = std::numbers::pi;

// The issue's bound for levels with r >= 0.25, as a fraction of the level's maximum.
constexpr double kOracleBound = 2e-3;
constexpr double kOracleBoundWide = 3e-3;  // alpha > 1, docs/specular.md#error-bounds
// The documented bound for r = 1/8 (docs/specular.md#error-bounds).
constexpr double kOracleBoundSmallR = 5e-3;
// White furnace: float storage and float moment sums (a few ulps of 1).
constexpr double kFurnace = 1e-5;

EnvLayout latlong(int w, int h) { return EnvLayout{Layout::LatLong, LatLongConvention::Gltf, w, h}; }

std::vector<float> randomMap(const EnvLayout& env, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> m(size_t(imageCount(env)) * env.width * env.height * 3);
    for (float& v : m) v = u(rng);
    return m;
}

// The issue's kernel, written from its vector form: D(h) (w.l)+ with h = normalize(w + l),
// D(h) = alpha^2 / (pi ((w.h)^2 (alpha^2 - 1) + 1)^2). Independent of the library's kernel.
double ggxKernel(const glm::dvec3& w, const glm::dvec3& l, double alpha) {
    const double wl = glm::dot(w, l);
    if (wl <= 0) return 0.0;
    const double wh = glm::dot(w, glm::normalize(w + l)), a2 = alpha * alpha;
    const double q = wh * wh * (a2 - 1.0) + 1.0;
    return a2 / (kPi * q * q) * wl;
}

double ggxKernel(double c, double alpha) {
    return ggxKernel(glm::dvec3(0, 0, 1), glm::dvec3(std::sqrt(std::max(0.0, 1 - c * c)), 0, c), alpha);
}

// Z = integral of the kernel over the sphere (1D: it depends on w.l only), by composite
// Simpson in theta with a fine grid (the lobe is at least 2 atan(1/64) wide here).
double kernelIntegral(double alpha, double power = 0.0) {
    const int n = 200000;
    double s = 0;
    for (int k = 0; k <= n; ++k) {
        const double t = 0.5 * kPi * k / n;
        const double wk = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
        s += wk * ggxKernel(std::cos(t), alpha) * std::pow(std::cos(t), power) * std::sin(t);
    }
    return 2 * kPi * s * (0.5 * kPi / n) / 3.0;
}

// Brute force over the source texels of a gltf lat-long map: each texel's kernel integral by
// midpoint sub-cells of exact solid angle, finer near the lobe peak.
glm::dvec3 oracle(const EnvLayout& env, const std::vector<float>& map, const glm::dvec3& w, double alpha, double z) {
    const int W = env.width, H = env.height;
    const double width = 2 * std::atan(alpha);
    const double tau = kPi / H;  // a texel's angular size (theta extent)
    glm::dvec3 sum(0.0);
    for (int j = 0; j < H; ++j) {
        for (int i = 0; i < W; ++i) {
            const double th = kPi * (j + 0.5) / H, ph = 2 * kPi * ((i + 0.5) / W - 0.5);
            const glm::dvec3 c(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
            const double ang = std::acos(std::clamp(glm::dot(c, w), -1.0, 1.0));
            if (ang - 2 * tau > 0.5 * kPi) continue;
            const int s = std::clamp(int(std::ceil(12 * tau / std::max(width, ang - 2 * tau))), 2, 96);
            double integral = 0;
            for (int b = 0; b < s; ++b) {
                const double t0 = kPi * (j + double(b) / s) / H, t1 = kPi * (j + double(b + 1) / s) / H;
                const double tm = 0.5 * (t0 + t1);
                for (int a = 0; a < s; ++a) {
                    const double p = 2 * kPi * ((i + (a + 0.5) / s) / W - 0.5);
                    const glm::dvec3 d(std::sin(tm) * std::cos(p), std::cos(tm), std::sin(tm) * std::sin(p));
                    const double omega = (2 * kPi / W / s) * (std::cos(t0) - std::cos(t1));
                    integral += omega * ggxKernel(w, d, alpha);
                }
            }
            const float* L = &map[(size_t(j) * W + i) * 3];
            sum += integral * glm::dvec3(L[0], L[1], L[2]);
        }
    }
    return sum / z;
}

// The same brute force over the texels of a GL cube source (Layout::Faces, face size n): each
// texel's kernel integral by midpoint sub-cells of exact solid angle, finer near the lobe peak.
glm::dvec3 oracleFaces(int n, const std::vector<float>& map, const glm::dvec3& w, double alpha, double z) {
    const double width = 2 * std::atan(alpha), tau = 2.0 / n;  // tau: a texel's largest extent
    glm::dvec3 sum(0.0);
    for (int f = 0; f < 6; ++f)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const glm::dvec3 c = cubeFaceDirection(f, (i + 0.5) / n, (j + 0.5) / n);
                const double ang = std::acos(std::clamp(glm::dot(c, w), -1.0, 1.0));
                if (ang - 2 * tau > 0.5 * kPi) continue;
                const int s = std::clamp(int(std::ceil(12 * tau / std::max(width, ang - 2 * tau))), 2, 96);
                double integral = 0;
                for (int b = 0; b < s; ++b)
                    for (int a = 0; a < s; ++a) {
                        const double s0 = (i + double(a) / s) / n, s1 = (i + double(a + 1) / s) / n;
                        const double t0 = (j + double(b) / s) / n, t1 = (j + double(b + 1) / s) / n;
                        const double omega = cubeRectSolidAngle(2 * s0 - 1, 2 * s1 - 1, 2 * t0 - 1, 2 * t1 - 1);
                        integral += omega * ggxKernel(w, cubeFaceDirection(f, 0.5 * (s0 + s1), 0.5 * (t0 + t1)), alpha);
                    }
                const float* L = &map[((size_t(f) * n + j) * n + i) * 3];
                sum += integral * glm::dvec3(L[0], L[1], L[2]);
            }
    return sum / z;
}

// Largest |ours - reference| over a level as a fraction of the level's largest reference value;
// reference(w, z) is an oracle for direction w with kernel integral z.
template <class Reference>
double levelError(const CubeLevel& lv, Reference&& reference) {
    const double z = kernelIntegral(lv.alpha);
    double worst = 0, peak = 0;
    const int n = lv.size;
    for (int f = 0; f < 6; ++f)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const glm::dvec3 ref = reference(cubeFaceDirection(f, (i + 0.5) / n, (j + 0.5) / n), z);
                const float* p = lv.face(f) + (size_t(j) * n + i) * 3;
                for (int c = 0; c < 3; ++c) {
                    worst = std::max(worst, std::abs(p[c] - ref[c]));
                    peak = std::max(peak, std::abs(ref[c]));
                }
            }
    return worst / peak;
}

// levelError against the lat-long oracle.
double oracleError(const EnvLayout& env, const std::vector<float>& map, const CubeLevel& lv) {
    return levelError(lv, [&](const glm::dvec3& w, double z) { return oracle(env, map, w, lv.alpha, z); });
}

std::vector<CubeLevel> run(const EnvLayout& env, const std::vector<float>& map, int size, int levels,
                           const glm::dmat3& transform = glm::dmat3(1.0)) {
    SpecularOptions o;
    o.size = size;
    o.levels = levels;
    o.transform = transform;
    auto r = prefilterSpecular(env, map.data(), o);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? *r : std::vector<CubeLevel>{};
}

TEST(Specular, KernelIsTheIssuesFormula) {
    for (double alpha : {0.01, 0.3, 1.0})
        for (double c : {-0.5, 0.0, 0.1, 0.7, 0.999, 1.0})
            EXPECT_NEAR(specularKernel(c, alpha), ggxKernel(c, alpha), 1e-9 * ggxKernel(1.0, alpha));
}

TEST(Specular, LevelsAndRoughness) {
    EXPECT_EQ(defaultSpecularLevels(256), 5);
    EXPECT_EQ(defaultSpecularLevels(16), 1);
    EXPECT_EQ(defaultSpecularLevels(8), 1);
    EXPECT_DOUBLE_EQ(levelRoughness(1, 5), 0.25);
    EXPECT_DOUBLE_EQ(levelRoughness(0, 1), 0.0);
    const auto lv = run(latlong(64, 32), std::vector<float>(64 * 32 * 3, 1.0f), 32, 0);
    ASSERT_EQ(lv.size(), 2u);
    EXPECT_EQ(lv[1].size, 16);
    EXPECT_DOUBLE_EQ(lv[1].roughness, 1.0);
    EXPECT_DOUBLE_EQ(lv[1].alpha, 1.0);
}

TEST(Specular, WhiteFurnaceEveryLayoutAndPath) {
    // Gather (coarse sources) and splat (fine sources) paths, several layouts.
    const std::vector<EnvLayout> layouts = {latlong(32, 16),
                                            latlong(1024, 512),
                                            {Layout::HCross, {}, 64, 48},
                                            {Layout::VCross, {}, 768, 1024},
                                            {Layout::Angular, {}, 64, 64},
                                            {Layout::MirrorBall, {}, 1024, 1024},
                                            {Layout::ExrCube, {}, 16, 96},
                                            {Layout::LatLong, LatLongConvention::OpenExr, 128, 64}};
    for (const EnvLayout& env : layouts) {
        const auto lv = run(env, std::vector<float>(size_t(env.width) * env.height * 3, 1.0f), 8, 3);
        ASSERT_EQ(lv.size(), 3u);
        double worst = 0;
        for (const CubeLevel& l : lv)
            for (float v : l.rgb) worst = std::max(worst, std::abs(v - 1.0));
        EXPECT_LT(worst, kFurnace) << layoutName(env.layout) << " " << env.width;
    }
}

TEST(Specular, OracleCoarseSourceRoughnessQuarterAndUp) {
    // 64 x 32 source, 16^2 x 5 levels (r = 0, .25, .5, .75, 1): a base cube of 128^2 faces, 48
    // times the source's texel count: the lat-long sub-texel splat.
    const EnvLayout env = latlong(64, 32);
    const auto map = randomMap(env, 7);
    const auto lv = run(env, map, 16, 5);
    for (int k = 1; k < 5; ++k) EXPECT_LT(oracleError(env, map, lv[size_t(k)]), kOracleBound) << "level " << k;
}

TEST(Specular, OracleCoarseCubeSourceGathered) {
    // Six 8^2 faces into 16^2 x 5 levels: the gather path, against the cube-source oracle.
    const int n = 8;
    const EnvLayout env{Layout::Faces, {}, n, n};
    const auto map = randomMap(env, 13);
    const auto lv = run(env, map, 16, 5);
    for (int k = 1; k < 5; ++k) {
        const double alpha = lv[size_t(k)].alpha;
        const double err =
            levelError(lv[size_t(k)], [&](const glm::dvec3& w, double z) { return oracleFaces(n, map, w, alpha, z); });
        EXPECT_LT(err, kOracleBound) << "level " << k;
    }
}

// Explicit per-level alphas (the Babylon .env chain): the default alphas give the same bits, and
// levels of alpha > 1 (as Babylon's last levels) and out of order match the oracle.
TEST(Specular, ExplicitLevelAlphas) {
    const EnvLayout env = latlong(64, 32);
    const auto map = randomMap(env, 5);
    const auto ref = run(env, map, 16, 3);
    SpecularOptions o;
    o.size = 16;
    o.level_alpha = {0.0, 0.25, 1.0};
    auto same = prefilterSpecular(env, map.data(), o);
    ASSERT_TRUE(same.ok());
    ASSERT_EQ(same->size(), 3u);
    for (size_t k = 0; k < 3; ++k) {
        EXPECT_EQ((*same)[k].rgb, ref[k].rgb) << k;
        EXPECT_DOUBLE_EQ((*same)[k].roughness, ref[k].roughness);
    }
    o.level_alpha = {0.0, 2.5, 0.3, 8.0};
    auto wide = prefilterSpecular(env, map.data(), o);
    ASSERT_TRUE(wide.ok());
    EXPECT_DOUBLE_EQ((*wide)[1].alpha, 2.5);
    EXPECT_DOUBLE_EQ((*wide)[1].roughness, std::sqrt(2.5));
    EXPECT_EQ((*wide)[0].rgb, ref[0].rgb);
    EXPECT_LT(oracleError(env, map, (*wide)[2]), kOracleBound);
    // alpha > 1 (Babylon's last levels, up to 8 at 4096): docs/specular.md#error-bounds.
    EXPECT_LT(oracleError(env, map, (*wide)[1]), kOracleBoundWide);
    EXPECT_LT(oracleError(env, map, (*wide)[3]), kOracleBoundWide);
    o.levels = 2;
    EXPECT_FALSE(prefilterSpecular(env, map.data(), o).ok());
    o.levels = 0;
    o.level_alpha = {0.0, -1.0};
    EXPECT_FALSE(prefilterSpecular(env, map.data(), o).ok());
    o.level_alpha.assign(6, 0.5);  // 16 has 5 levels
    EXPECT_FALSE(prefilterSpecular(env, map.data(), o).ok());
}

TEST(Specular, OracleFineSourceWithSun) {
    // 128 x 64 source (finer than the base cube: the splat path) with a sun 1000x the sky.
    const EnvLayout env = latlong(128, 64);
    auto map = randomMap(env, 11);
    for (int c = 0; c < 3; ++c) map[(size_t(20) * 128 + 37) * 3 + c] = 1000.0f;
    const auto lv = run(env, map, 8, 3);
    for (int k = 1; k < 3; ++k) EXPECT_LT(oracleError(env, map, lv[size_t(k)]), kOracleBound) << "level " << k;
}

TEST(Specular, OracleSharpLobeAroundASun) {
    // alpha = 1/64 (r = 1/8), the chord form of the kernel (docs/specular.md#quadrature), on the
    // 7 x 7 texels around a 1000x sun of a 128 x 64 source: the lobe's peak is where the dot
    // form's rounding would be largest.
    const EnvLayout env = latlong(128, 64);
    auto map = randomMap(env, 11);
    for (int c = 0; c < 3; ++c) map[(size_t(20) * 128 + 37) * 3 + c] = 1000.0f;
    SpecularOptions o;
    o.size = 64;
    o.level_alpha = {0.0, 1.0 / 64};
    auto r = prefilterSpecular(env, map.data(), o);
    ASSERT_TRUE(r.ok());
    const CubeLevel& lv = (*r)[1];
    const double z = kernelIntegral(lv.alpha);
    int face = 0;
    double s = 0, t = 0;
    cubeFaceCoords(texelGeometry(env, 0, 37, 20).dir, face, s, t);
    const int n = lv.size, ci = int(s * n), cj = int(t * n);
    double worst = 0, peak = 0;
    for (int j = std::max(0, cj - 3); j <= std::min(n - 1, cj + 3); ++j)
        for (int i = std::max(0, ci - 3); i <= std::min(n - 1, ci + 3); ++i) {
            const glm::dvec3 ref = oracle(env, map, cubeFaceDirection(face, (i + 0.5) / n, (j + 0.5) / n), lv.alpha, z);
            const float* p = lv.face(face) + (size_t(j) * n + i) * 3;
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(p[c] - ref[c])), peak = std::max(peak, ref[c]);
        }
    EXPECT_GT(peak, 100.0);  // the sun is in the window
    EXPECT_LT(worst / peak, kOracleBound);
}

// Slow (a 256^2 x 9 chain): registered as its own ctest with the label `slow`
// (tests/CMakeLists.txt), hence DISABLED_ in the unit run.
TEST(SpecularSlow, DISABLED_OracleSmallRoughnessBound) {
    // 9 levels: level 1 has r = 1/8 (alpha = 1/64), the documented bound for r < 1/4.
    const EnvLayout env = latlong(64, 32);
    const auto map = randomMap(env, 3);
    const auto lv = run(env, map, 256, 9);
    // The oracle on 6 x 128^2 texels is slow; a strided subset of level 1 rows keeps it short.
    CubeLevel sub = lv[1];
    const int n = sub.size;
    const double z = kernelIntegral(sub.alpha);
    double worst = 0, peak = 0;
    for (int f = 0; f < 6; ++f)
        for (int j = 3; j < n; j += 41)
            for (int i = 5; i < n; i += 37) {
                const glm::dvec3 ref =
                    oracle(env, map, cubeFaceDirection(f, (i + 0.5) / n, (j + 0.5) / n), sub.alpha, z);
                const float* p = sub.face(f) + (size_t(j) * n + i) * 3;
                for (int c = 0; c < 3; ++c)
                    worst = std::max(worst, std::abs(p[c] - ref[c])), peak = std::max(peak, ref[c]);
            }
    EXPECT_LT(worst / peak, kOracleBoundSmallR);
}

TEST(Specular, SingleBrightTexelGivesTheGgxLobe) {
    // All the energy of one tiny texel: P(w) = E K(w.d0) / Z, the lobe in closed form.
    const EnvLayout env = latlong(512, 256);
    std::vector<float> map(size_t(512) * 256 * 3, 0.0f);
    const int i0 = 300, j0 = 100;
    for (int c = 0; c < 3; ++c) map[(size_t(j0) * 512 + i0) * 3 + c] = 1e4f;
    const TexelGeometry g = texelGeometry(env, 0, i0, j0);
    const auto lv = run(env, map, 32, 3);
    for (int k = 1; k < 3; ++k) {
        const CubeLevel& l = lv[size_t(k)];
        const double z = kernelIntegral(l.alpha);
        double worst = 0, peak = 0;
        for (int f = 0; f < 6; ++f)
            for (int j = 0; j < l.size; ++j)
                for (int i = 0; i < l.size; ++i) {
                    const glm::dvec3 w = cubeFaceDirection(f, (i + 0.5) / l.size, (j + 0.5) / l.size);
                    const double ref = 1e4 * g.solid_angle * ggxKernel(w, g.dir, l.alpha) / z;
                    worst = std::max(worst, std::abs(l.face(f)[(size_t(j) * l.size + i) * 3] - ref));
                    peak = std::max(peak, ref);
                }
        EXPECT_LT(worst / peak, kOracleBound) << "level " << k;
    }
}

// f(d) = c + b.d: level k >= 1 gives c + mu b.w with mu = integral K cos / integral K.
void expectLinear(const std::vector<CubeLevel>& lv, double c, const glm::dvec3& b, double tol) {
    for (size_t k = 1; k < lv.size(); ++k) {
        const CubeLevel& l = lv[k];
        const double mu = kernelIntegral(l.alpha, 1.0) / kernelIntegral(l.alpha);
        double worst = 0;
        for (int f = 0; f < 6; ++f)
            for (int j = 0; j < l.size; ++j)
                for (int i = 0; i < l.size; ++i) {
                    const glm::dvec3 w = cubeFaceDirection(f, (i + 0.5) / l.size, (j + 0.5) / l.size);
                    worst =
                        std::max(worst, std::abs(l.face(f)[(size_t(j) * l.size + i) * 3] - (c + mu * glm::dot(b, w))));
                }
        EXPECT_LT(worst, tol) << "level " << k;
    }
}

TEST(Specular, LatLongAndCubeInputsAgree) {
    const double c = 2.0;
    const glm::dvec3 b(0.6, -0.8, 0.3);
    const EnvLayout ll = latlong(256, 128), cross{Layout::HCross, {}, 4 * 64, 3 * 64};
    std::vector<float> a(size_t(256) * 128 * 3), x(size_t(256) * 192 * 3, 0.0f);
    for (int j = 0; j < 128; ++j)
        for (int i = 0; i < 256; ++i)
            for (int ch = 0; ch < 3; ++ch)
                a[(size_t(j) * 256 + i) * 3 + ch] = float(c + glm::dot(b, texelGeometry(ll, 0, i, j).dir));
    for (int j = 0; j < 192; ++j)
        for (int i = 0; i < 256; ++i) {
            const TexelGeometry g = texelGeometry(cross, 0, i, j);
            if (g.solid_angle > 0)
                for (int ch = 0; ch < 3; ++ch) x[(size_t(j) * 256 + i) * 3 + ch] = float(c + glm::dot(b, g.dir));
        }
    const auto la = run(ll, a, 8, 3), lx = run(cross, x, 8, 3);
    // Resampling bound: |b| times the largest source texel radius (lat-long: pi/128 / sqrt 2).
    const double resample = glm::length(b) * kPi / 128;
    expectLinear(la, c, b, resample + kOracleBound * (c + glm::length(b)));
    expectLinear(lx, c, b, resample + kOracleBound * (c + glm::length(b)));
    for (size_t k = 0; k < la.size(); ++k)
        for (size_t t = 0; t < la[k].rgb.size(); ++t) ASSERT_NEAR(la[k].rgb[t], lx[k].rgb[t], 2 * resample) << k;
}

TEST(Specular, RotationOptionEqualsRotatedInput) {
    // --rotate-y 90 moves a gltf lat-long map by a quarter turn: value at phi = old value at
    // phi + 90 degrees, i.e. W/4 columns further. A source finer than the base cube (the splat
    // path): texel centres sit at half-integer columns, never on a cube texel edge, so both give
    // the same assignment. (The gather path's part centres can lie exactly on a source texel
    // edge, the cube diagonals, where either neighbour is a correct reading.)
    const int W = 512, H = 256;
    const EnvLayout env = latlong(W, H);
    const auto map = randomMap(env, 5);
    std::vector<float> shifted(map.size());
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i)
            for (int c = 0; c < 3; ++c)
                shifted[(size_t(j) * W + i) * 3 + c] = map[(size_t(j) * W + (i + W / 4) % W) * 3 + c];
    FrameOptions fr;
    fr.rotate_y_deg = 90;
    const auto a = run(env, map, 8, 3, frameTransform(fr)), b = run(env, shifted, 8, 3);
    for (size_t k = 0; k < a.size(); ++k)
        for (size_t t = 0; t < a[k].rgb.size(); ++t) ASSERT_NEAR(a[k].rgb[t], b[k].rgb[t], 1e-5) << k << " " << t;
}

TEST(Specular, SameBitsForAnyThreadCount) {
    const EnvLayout env = latlong(512, 256);
    const auto map = randomMap(env, 9);
    SpecularOptions o;
    o.size = 32;  // level 1 (16^2) has 4 tiles of 8 x 8 per face
    o.levels = 3;
    o.exec.threads = 1;
    auto a = prefilterSpecular(env, map.data(), o);
    o.exec.threads = 2;
    auto b = prefilterSpecular(env, map.data(), o);
    ASSERT_TRUE(a.ok() && b.ok());
    for (size_t k = 0; k < a->size(); ++k) EXPECT_EQ((*a)[k].rgb, (*b)[k].rgb);
}

TEST(Specular, Errors) {
    const EnvLayout env = latlong(8, 4);
    std::vector<float> map(8 * 4 * 3, 1.0f);
    SpecularOptions o;
    o.size = 24;
    auto r = prefilterSpecular(env, map.data(), o);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
    EXPECT_NE(r.error().message.find("power of two"), std::string::npos);
    o.size = 16;
    o.levels = 6;
    r = prefilterSpecular(env, map.data(), o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("1..5"), std::string::npos) << r.error().message;
    o.levels = 0;
    map[5] = std::nanf("");
    r = prefilterSpecular(env, map.data(), o);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::NonFinite);
    o.nonfinite = NonfinitePolicy::Zero;
    EXPECT_TRUE(prefilterSpecular(env, map.data(), o).ok());
}

}  // namespace
}  // namespace probe
