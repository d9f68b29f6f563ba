// SPDX-License-Identifier: Apache-2.0
// Irradiance: white furnace, closed-form cap irradiance, brute-force double oracles, the
// Ramamoorthi-Hanrahan matrices, determinism, the prefilter and the comparison metrics.
#include <probe/irradiance.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <probe/sh.h>

#include "irradiance_oracle.h"

namespace probe {
namespace {

constexpr double kPi = std::numbers::pi;

// float32 storage of a map value: half an ulp is 2^-24 ~ 6e-8 relative.
constexpr double kFloatStorage = 1.2e-7;

EnvLayout latlong(int w, int h, LatLongConvention c = LatLongConvention::Gltf) {
    return EnvLayout{Layout::LatLong, c, w, h};
}

std::vector<float> constantMap(const EnvLayout& env, float value) {
    return std::vector<float>(size_t(imageCount(env)) * env.width * env.height * 3, value);
}

// Normals in the x-y plane at angle beta from +Y, beta = 0 .. 180 degrees in 0.1 degree steps
// (so beta = 0 and 90 degrees, where the SH error of a cap peaks, are among them).
std::vector<glm::dvec3> betaNormals(std::vector<double>& betas) {
    std::vector<glm::dvec3> n;
    for (int i = 0; i <= 1800; ++i) {
        double b = kPi * i / 1800.0;
        betas.push_back(b);
        n.emplace_back(std::sin(b), std::cos(b), 0.0);
    }
    return n;
}

// Closed-form irradiance of a uniform cap of radiance 1 and half-angle alpha, for a normal at
// angle beta from the cap axis (Snyder 1996, as in Lagarde & de Rousiers, "Moving Frostbite to
// PBR", sphere-light illuminance). Checked against a brute-force quadrature while deriving.
double capIrradiance(double alpha, double beta) {
    if (std::abs(alpha - kPi / 2) < 1e-15) return kPi * (1.0 + std::cos(beta)) / 2.0;
    const double s2 = std::sin(alpha) * std::sin(alpha);
    if (beta <= kPi / 2 - alpha) return kPi * std::cos(beta) * s2;
    if (beta >= kPi / 2 + alpha) return 0.0;
    const double x = std::sqrt(1.0 / s2 - 1.0);
    const double y = -x / std::tan(beta);
    const double z = std::sin(beta) * std::sqrt(std::max(0.0, 1.0 - y * y));
    return (std::cos(beta) * std::acos(y) - x * z) * s2 + std::atan(z / x);
}

// The order-2 SH irradiance of the same cap, from its zonal coefficients about the cap axis:
// L_l0 = 2 pi sqrt((2l+1)/4pi) int_{cos a}^1 P_l, so E_sh = sum_l A_l (2l+1)/(4 pi) 2 pi int P_l P_l(cos b):
//   (pi/2)(1 - c) + (pi/2) sin^2(a) cos(b) + (5 pi/16) c sin^2(a) (3 cos^2 b - 1)/2,  c = cos a.
double capShIrradiance(double alpha, double beta) {
    const double c = std::cos(alpha), s2 = 1.0 - c * c, cb = std::cos(beta);
    return kPi / 2 * (1 - c) + kPi / 2 * s2 * cb + 5 * kPi / 16 * c * s2 * (3 * cb * cb - 1) / 2;
}

// A gltf lat-long map of a cap of half-angle alpha around +Y. With H = 180 every row is 1 degree,
// so a cap of a whole number of degrees is exactly the top rows: the piecewise-constant map IS the cap.
std::vector<float> capMap(const EnvLayout& env, double alpha_deg) {
    std::vector<float> rgb(size_t(env.width) * env.height * 3, 0.0f);
    const int rows = int(std::lround(alpha_deg * env.height / 180.0));
    std::fill(rgb.begin(), rgb.begin() + size_t(rows) * env.width * 3, 1.0f);
    return rgb;
}

// ---------------------------------------------------------------------------------------------

TEST(IrradianceSh, WhiteFurnaceIsPi) {
    // docs/conventions.md#spherical-harmonics: white furnace E(n) = pi within 1e-12 for gltf lat-long (exact cell
    // integrals).
    constexpr double kTol = 1e-12;
    const EnvLayout in = latlong(64, 32);
    std::vector<float> rgb = constantMap(in, 1.0f);
    ProjectOptions po;
    Result<ShCoeffs> l = projectSh(in, rgb.data(), po);
    ASSERT_TRUE(l) << l.error().message;
    for (const EnvLayout& out : {latlong(32, 16), latlong(32, 16, LatLongConvention::OpenExr),
                                 EnvLayout{Layout::HCross, LatLongConvention::Gltf, 32, 24},
                                 EnvLayout{Layout::ExrCube, LatLongConvention::Gltf, 8, 48}}) {
        std::vector<glm::dvec3> dirs;
        std::vector<double> omega;
        layoutDirections(out, dirs, omega);
        for (size_t k = 0; k < dirs.size(); ++k) {
            if (omega[k] <= 0.0) continue;
            glm::dvec3 e = shIrradiance(*l, dirs[k]);
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(e[c], kPi, kTol * kPi);
        }
        Result<IrradianceMap> map = shIrradianceMap(*l, out);
        ASSERT_TRUE(map) << map.error().message;
        for (size_t k = 0; k < dirs.size(); ++k)
            for (int c = 0; c < 3; ++c) {
                double expected = omega[k] > 0.0 ? kPi : 0.0;  // texels outside the map hold 0
                ASSERT_NEAR(map->rgb[k * 3 + c], expected, kFloatStorage * kPi);
            }
        Result<IrradianceMap> map_pi = shIrradianceMap(*l, out, IrradianceNormalization::EOverPi);
        ASSERT_TRUE(map_pi);
        for (size_t k = 0; k < dirs.size(); ++k) {
            if (omega[k] > 0.0) {
                ASSERT_NEAR(map_pi->rgb[k * 3], 1.0, kFloatStorage);
            }
        }
    }
}

TEST(IrradianceExact, WhiteFurnaceIsPiAt2048x1024) {
    // Quadrature error of the exact method: only texels crossed by the terminator n.w = 0 are not
    // integrated exactly (their mean direction is exact in closed form); measured ~1e-7 relative at
    // 2048x1024 (docs/irradiance.md). Plus float accumulation (~1e-7). The issue requires 1e-6.
    constexpr double kTol = 1e-6;
    const EnvLayout in = latlong(2048, 1024);
    std::vector<float> rgb = constantMap(in, 1.0f);
    Result<CosineSamples> s = cosineSamples(in, rgb.data());
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(s->input_texels, 2048LL * 1024);
    EXPECT_NEAR(s->energy.x, 4 * kPi, 1e-12 * 4 * kPi);  // exact solid angles sum to 4 pi
    std::vector<glm::dvec3> dirs;
    std::vector<double> omega;
    layoutDirections(latlong(32, 16), dirs, omega);
    dirs.push_back(glm::dvec3(0, 1, 0));
    dirs.push_back(glm::normalize(glm::dvec3(0.3, -0.2, 0.9)));
    std::vector<glm::dvec3> e = exactIrradiance(*s, dirs);
    double worst = 0.0;
    for (const glm::dvec3& v : e)
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(v[c] - kPi) / kPi);
    EXPECT_LT(worst, kTol);
    RecordProperty("white_furnace_exact_max_rel", std::to_string(worst));
}

// Exact method against a double-precision oracle on a tiny map with random radiance: the oracle
// computes each texel's mean direction by 5x5 Gauss-Legendre quadrature of w sin(theta) over the
// cell (independent of the closed form) and sums L Omega max(0, n.a) in double.
TEST(IrradianceExact, MatchesDoubleOracleOnTinyLatLong) {
    // float samples and float partial sums: ~1e-7 relative to the largest irradiance.
    constexpr double kTol = 1e-6;
    const int w = 16, h = 8;
    const EnvLayout in = latlong(w, h);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 4.0f);
    std::vector<float> rgb(size_t(w) * h * 3);
    for (float& v : rgb) v = u(rng);
    const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
    const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                          0.2369268850561891};
    std::vector<glm::dvec3> mean_dir(size_t(w) * h);
    std::vector<double> cell_omega(size_t(w) * h);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const double t0 = kPi * j / h, t1 = kPi * (j + 1) / h;
            const double p0 = 2 * kPi * (double(i) / w - 0.5), p1 = 2 * kPi * (double(i + 1) / w - 0.5);
            glm::dvec3 m(0.0);
            double om = 0.0;
            for (int a = 0; a < 5; ++a)
                for (int b = 0; b < 5; ++b) {
                    const double t = 0.5 * (t0 + t1) + 0.5 * (t1 - t0) * gx[a];
                    const double p = 0.5 * (p0 + p1) + 0.5 * (p1 - p0) * gx[b];
                    const double wt = gw[a] * gw[b] * 0.25 * (t1 - t0) * (p1 - p0) * std::sin(t);
                    m += wt * glm::dvec3(std::sin(t) * std::cos(p), std::cos(t), std::sin(t) * std::sin(p));
                    om += wt;
                }
            mean_dir[size_t(j) * w + i] = m / om;
            cell_omega[size_t(j) * w + i] = om;
        }
    std::vector<glm::dvec3> normals;
    std::mt19937 rn(11);
    std::normal_distribution<double> g;
    for (int k = 0; k < 200; ++k) normals.push_back(glm::normalize(glm::dvec3(g(rn), g(rn), g(rn))));
    Result<CosineSamples> s = cosineSamples(in, rgb.data());
    ASSERT_TRUE(s);
    std::vector<glm::dvec3> e = exactIrradiance(*s, normals);
    double max_ref = 0.0, max_err = 0.0;
    for (size_t k = 0; k < normals.size(); ++k) {
        glm::dvec3 ref(0.0);
        for (size_t t = 0; t < mean_dir.size(); ++t) {
            const double c = std::max(0.0, glm::dot(normals[k], mean_dir[t]));
            ref += c * cell_omega[t] * glm::dvec3(rgb[t * 3], rgb[t * 3 + 1], rgb[t * 3 + 2]);
        }
        for (int c = 0; c < 3; ++c) {
            max_ref = std::max(max_ref, std::abs(ref[c]));
            max_err = std::max(max_err, std::abs(e[k][c] - ref[c]));
        }
    }
    EXPECT_LT(max_err / max_ref, kTol);
}

TEST(IrradianceExact, MatchesDoubleOracleOnTinyCross) {
    // Other layouts use the texel-centre direction: the oracle is the same sum in double over
    // texelGeometry(). Tolerance: float storage and accumulation.
    constexpr double kTol = 1e-6;
    const EnvLayout in{Layout::HCross, LatLongConvention::Gltf, 16, 12};
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 2.0f);
    std::vector<float> rgb(size_t(16) * 12 * 3);
    for (float& v : rgb) v = u(rng);
    Result<CosineSamples> s = cosineSamples(in, rgb.data());
    ASSERT_TRUE(s);
    EXPECT_EQ(s->input_texels, 6LL * 4 * 4);  // empty cross cells have no solid angle
    std::vector<glm::dvec3> normals;
    std::vector<double> unused;
    layoutDirections(latlong(16, 8), normals, unused);
    std::vector<glm::dvec3> e = exactIrradiance(*s, normals);
    double max_ref = 0.0, max_err = 0.0;
    for (size_t k = 0; k < normals.size(); ++k) {
        glm::dvec3 ref(0.0);
        for (int j = 0; j < 12; ++j)
            for (int i = 0; i < 16; ++i) {
                TexelGeometry t = texelGeometry(in, 0, i, j);
                const size_t q = (size_t(j) * 16 + i) * 3;
                ref += std::max(0.0, glm::dot(normals[k], t.dir)) * t.solid_angle *
                       glm::dvec3(rgb[q], rgb[q + 1], rgb[q + 2]);
            }
        for (int c = 0; c < 3; ++c) {
            max_ref = std::max(max_ref, std::abs(ref[c]));
            max_err = std::max(max_err, std::abs(e[k][c] - ref[c]));
        }
    }
    EXPECT_LT(max_err / max_ref, kTol);
}

// Uniform cap of half-angle alpha centred on +Y, both methods against the closed forms.
struct CapCase {
    double alpha_deg;
    double sh_max_err_rel_to_max;  // max_beta |E_sh - E| / E(0), derived from the two closed forms
    double exact_tol_rel_to_max;   // quadrature error of the exact method on the 360x180 map
};

class IrradianceCap : public ::testing::TestWithParam<CapCase> {};

TEST_P(IrradianceCap, BothMethodsMatchClosedForm) {
    const CapCase cc = GetParam();
    const double alpha = cc.alpha_deg * kPi / 180.0;
    const EnvLayout in = latlong(360, 180);
    std::vector<float> rgb = capMap(in, cc.alpha_deg);
    std::vector<double> betas;
    std::vector<glm::dvec3> normals = betaNormals(betas);
    const double e_max = capIrradiance(alpha, 0.0);

    // SH method: the projection of the exact cap (exact cell integrals) evaluates to the
    // closed-form band-limited irradiance; 1e-12 relative to max (double rounding).
    constexpr double kShTol = 1e-12;
    ProjectOptions po;
    Result<ShCoeffs> l = projectSh(in, rgb.data(), po);
    ASSERT_TRUE(l) << l.error().message;
    double sh_vs_form = 0.0, sh_err = 0.0;
    for (size_t k = 0; k < normals.size(); ++k) {
        const double e_sh = shIrradiance(*l, normals[k]).y;
        sh_vs_form = std::max(sh_vs_form, std::abs(e_sh - capShIrradiance(alpha, betas[k])));
        sh_err = std::max(sh_err, std::abs(e_sh - capIrradiance(alpha, betas[k])));
    }
    EXPECT_LT(sh_vs_form / e_max, kShTol);
    // The SH (order 2) error itself shrinks as alpha grows; the values are the maxima over beta
    // of the two closed forms (alpha = 10: at beta = 90; 45: at beta = 0; 90: zero, because a
    // hemisphere has no even band above 0 and A_l = 0 for odd l > 1).
    constexpr double kDerivedTol = 1e-9;
    EXPECT_NEAR(sh_err / e_max, cc.sh_max_err_rel_to_max, kDerivedTol);

    // Exact method against the closed form.
    Result<CosineSamples> s = cosineSamples(in, rgb.data());
    ASSERT_TRUE(s);
    std::vector<glm::dvec3> e = exactIrradiance(*s, normals);
    double exact_err = 0.0;
    for (size_t k = 0; k < normals.size(); ++k)
        exact_err = std::max(exact_err, std::abs(e[k].y - capIrradiance(alpha, betas[k])));
    EXPECT_LT(exact_err / e_max, cc.exact_tol_rel_to_max);
    RecordProperty("exact_err_rel_to_max", std::to_string(exact_err / e_max));
}

// Exact tolerances: at 1-degree texels the terminator-crossing texels give an O(h^2) error.
// Measured values are in docs/irradiance.md; the bound is h^2 / 4 with h = 1 degree = 7.6e-5.
INSTANTIATE_TEST_SUITE_P(Alphas, IrradianceCap,
                         ::testing::Values(CapCase{10.0, 0.060849232476036706, 7.6e-5},
                                           CapCase{45.0, 0.013864087934248684, 7.6e-5}, CapCase{90.0, 0.0, 7.6e-5}));

TEST(IrradianceSh, EqualsMatricesAtEveryTexelCentre) {
    // E(n) from sum A_l L_lm Y_lm equals n^T M n (Ramamoorthi-Hanrahan), 1e-12 relative to max.
    constexpr double kTol = 1e-12;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    ShCoeffs l = ShCoeffs::zero(2);
    for (glm::dvec3& c : l.rgb) c = glm::dvec3(u(rng), u(rng), u(rng));
    l.rgb[0] += glm::dvec3(3.0);
    const IrradianceMatrices m = irradianceMatrices(l);
    for (const EnvLayout& out : {latlong(64, 32), latlong(64, 32, LatLongConvention::OpenExr),
                                 EnvLayout{Layout::VCross, LatLongConvention::Gltf, 24, 32},
                                 EnvLayout{Layout::HStrip, LatLongConvention::Gltf, 48, 8}}) {
        std::vector<glm::dvec3> dirs;
        std::vector<double> omega;
        layoutDirections(out, dirs, omega);
        double max_e = 0.0, max_d = 0.0;
        for (size_t k = 0; k < dirs.size(); ++k) {
            if (omega[k] <= 0.0) continue;
            glm::dvec3 a = shIrradiance(l, dirs[k]), b = evalMatrices(m, dirs[k]);
            for (int c = 0; c < 3; ++c) {
                max_e = std::max(max_e, std::abs(b[c]));
                max_d = std::max(max_d, std::abs(a[c] - b[c]));
            }
        }
        EXPECT_LT(max_d / max_e, kTol) << layoutName(out.layout);
    }
}

TEST(IrradianceSh, RoundTripThroughProjection) {
    // An E/pi irradiance lat-long, projected again (order 2, no window), gives back E_lm / pi.
    // The map holds E at texel centres while the gltf projection integrates each cell exactly
    // (piecewise-constant): the difference is the midpoint-rule error, O(h^2) per band, bounded by
    // h^2/4 * max|E| for l <= 2 (h = pi/H); plus float storage.
    const int h = 128;
    const double hh = kPi / h;
    const double kTol = hh * hh / 4.0 + 1e-6;
    ShCoeffs l = ShCoeffs::zero(2);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    for (glm::dvec3& c : l.rgb) c = glm::dvec3(u(rng), u(rng), u(rng));
    l.rgb[0] = glm::dvec3(2.0, 1.5, 1.0);
    Result<IrradianceMap> map = shIrradianceMap(l, latlong(2 * h, h), IrradianceNormalization::EOverPi);
    ASSERT_TRUE(map);
    ProjectOptions po;
    Result<ShCoeffs> back = projectSh(map->layout, map->rgb.data(), po);
    ASSERT_TRUE(back) << back.error().message;
    const ShCoeffs e = irradianceFromRadiance(l);
    double max_e = 0.0, max_d = 0.0;
    for (int i = 0; i < 9; ++i)
        for (int c = 0; c < 3; ++c) {
            max_e = std::max(max_e, std::abs(e.rgb[i][c] / kPi));
            max_d = std::max(max_d, std::abs(back->rgb[i][c] - e.rgb[i][c] / kPi));
        }
    EXPECT_LT(max_d / max_e, kTol);
    RecordProperty("round_trip_rel", std::to_string(max_d / max_e));
}

TEST(IrradianceExact, BitIdenticalForAnyThreadCount) {
    const EnvLayout in = latlong(128, 64);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0.0f, 10.0f);
    std::vector<float> rgb(size_t(128) * 64 * 3);
    for (float& v : rgb) v = u(rng);
    std::vector<IrradianceMap> maps;
    for (int t : {1, 2, 3, 8}) {
        ExecOptions ex;
        ex.threads = t;
        Result<IrradianceMap> m =
            exactIrradianceMap(in, rgb.data(), latlong(40, 20), IrradianceNormalization::E, {}, ex);
        ASSERT_TRUE(m);
        maps.push_back(std::move(*m));
    }
    for (size_t k = 1; k < maps.size(); ++k) EXPECT_EQ(maps[k].rgb, maps[0].rgb);
}

TEST(IrradianceExact, PrefilterPreservesEnergyAndKeepsTheSun) {
    const EnvLayout in = latlong(256, 128);
    std::vector<float> rgb(size_t(256) * 128 * 3);
    for (int j = 0; j < 128; ++j)
        for (int i = 0; i < 256; ++i)
            for (int c = 0; c < 3; ++c)
                rgb[(size_t(j) * 256 + i) * 3 + c] = float(1.0 + 0.5 * std::sin(0.05 * i + c) * std::cos(0.07 * j));
    // a "sun": one texel 1e5 times brighter
    for (int c = 0; c < 3; ++c) rgb[(size_t(40) * 256 + 77) * 3 + c] = 1e5f;
    Result<CosineSamples> full = cosineSamples(in, rgb.data());
    ExactOptions po;
    po.prefilter = 4;
    Result<CosineSamples> pre = cosineSamples(in, rgb.data(), po);
    ASSERT_TRUE(full && pre);
    EXPECT_EQ(pre->bright_texels, 1);
    EXPECT_EQ(pre->size(), size_t(64 * 32 + 1));
    // energy: sum of w is preserved (float storage of each sample's w)
    double sum_full = 0.0, sum_pre = 0.0;
    for (size_t k = 0; k < full->size(); ++k) sum_full += full->wr[k];
    for (size_t k = 0; k < pre->size(); ++k) sum_pre += pre->wr[k];
    EXPECT_NEAR(sum_pre, sum_full, 1e-6 * sum_full);
    EXPECT_DOUBLE_EQ(pre->energy.x, full->energy.x);
    // prefiltered irradiance within 1e-3 relative to max of the full sum (the target of
    // docs/irradiance.md#prefilter---prefilter-n)
    std::vector<glm::dvec3> normals;
    std::vector<double> omega;
    layoutDirections(latlong(64, 32), normals, omega);
    std::vector<glm::dvec3> a = exactIrradiance(*full, normals), b = exactIrradiance(*pre, normals);
    double max_e = 0.0, max_d = 0.0;
    for (size_t k = 0; k < normals.size(); ++k)
        for (int c = 0; c < 3; ++c) {
            max_e = std::max(max_e, a[k][c]);
            max_d = std::max(max_d, std::abs(a[k][c] - b[k][c]));
        }
    EXPECT_LT(max_d / max_e, 1e-3);
}

TEST(IrradianceCompare, MetricsOnKnownDifferences) {
    const EnvLayout lay = latlong(32, 16);
    IrradianceMap b{lay, std::vector<float>(32 * 16 * 3, 2.0f)};
    IrradianceMap a = b;
    for (float& v : a.rgb) v = 2.02f;  // +1% everywhere
    Result<IrradianceComparison> r = compareIrradiance(a, b);
    ASSERT_TRUE(r);
    constexpr double kTol = 1e-6;  // 2.02f is not exact in float
    for (const ErrorStats* s : {&r->r, &r->g, &r->b, &r->luminance}) {
        EXPECT_NEAR(s->mean_rel, 0.01, kTol);
        EXPECT_NEAR(s->max_rel, 0.01, kTol);
        EXPECT_NEAR(s->rel_l2, 0.01, kTol);
        EXPECT_NEAR(s->max_rel_to_max, 0.01, kTol);
    }
    // zero reference: eps = 1e-3 mean|B| keeps rel finite; one texel differs by 1 where B = 0
    IrradianceMap z{lay, std::vector<float>(32 * 16 * 3, 1.0f)};
    for (int i = 0; i < 32; ++i) z.rgb[(size_t(8) * 32 + i) * 3] = 0.0f;  // a row of zeros in R
    IrradianceMap z2 = z;
    z2.rgb[(size_t(8) * 32 + 5) * 3] = 0.5f;
    Result<IrradianceComparison> rz = compareIrradiance(z2, z);
    ASSERT_TRUE(rz);
    EXPECT_GT(rz->r.max_rel, 100.0);  // 0.5 / (1e-3 * ~0.94)
    EXPECT_TRUE(std::isfinite(rz->r.max_rel));
    EXPECT_EQ(rz->g.max_rel, 0.0);
    // mismatched sizes are refused
    IrradianceMap other{latlong(16, 8), std::vector<float>(16 * 8 * 3, 1.0f)};
    EXPECT_FALSE(compareIrradiance(other, b));
}

TEST(IrradianceErrors, BadCoefficientsAndPixels) {
    ShCoeffs l = ShCoeffs::zero(2);
    l.rgb.pop_back();  // 8 instead of 9
    Result<IrradianceMap> m = shIrradianceMap(l, latlong(8, 4));
    ASSERT_FALSE(m);
    EXPECT_EQ(m.error().code, ErrorCode::InvalidArgument);
    ShCoeffs n = ShCoeffs::zero(2);
    n.rgb[4].y = std::nan("");
    m = shIrradianceMap(n, latlong(8, 4));
    ASSERT_FALSE(m);
    EXPECT_EQ(m.error().code, ErrorCode::NonFinite);
    EXPECT_FALSE(shIrradianceMap(ShCoeffs::zero(2), latlong(9, 4)));  // not 2:1

    const EnvLayout in = latlong(8, 4);
    std::vector<float> rgb = constantMap(in, 1.0f);
    rgb[(1 * 8 + 3) * 3 + 1] = std::numeric_limits<float>::infinity();
    rgb[(2 * 8 + 0) * 3 + 0] = std::nanf("");
    Result<CosineSamples> s = cosineSamples(in, rgb.data());
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, ErrorCode::NonFinite);
    EXPECT_NE(s.error().message.find("2 non-finite"), std::string::npos) << s.error().message;
    EXPECT_NE(s.error().message.find("(3, 1)"), std::string::npos) << s.error().message;
    ExactOptions zero;
    zero.nonfinite = NonfinitePolicy::Zero;
    s = cosineSamples(in, rgb.data(), zero);
    ASSERT_TRUE(s);
    ExactOptions bad;
    bad.prefilter = 0;
    EXPECT_FALSE(cosineSamples(in, rgb.data(), bad));
}

TEST(IrradianceBothMethods, LinearRadianceInEveryOutputLayout) {
    // L(w) = a + b.w gives E(n) = a pi + (2 pi / 3) b.n exactly (both methods, bands 0..1 only).
    // The map samples L at texel centres and both methods treat it as piecewise constant, so each
    // differs from the closed form by the O(h^2) midpoint error (h = pi/H = 0.025 here): bound
    // h^2/2 relative to max. A wrong face orientation or frame would be an O(1) error.
    const int w = 256, h = 128;
    const double hh = kPi / h;
    const double kTol = hh * hh / 2;
    const glm::dvec3 b(0.5, 0.25, -0.3);
    const EnvLayout in = latlong(w, h);
    std::vector<float> rgb(size_t(w) * h * 3);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const double l = 1.0 + glm::dot(b, texelGeometry(in, 0, i, j).dir);
            for (int c = 0; c < 3; ++c) rgb[(size_t(j) * w + i) * 3 + c] = float(l);
        }
    ProjectOptions po;
    Result<ShCoeffs> l = projectSh(in, rgb.data(), po);
    ASSERT_TRUE(l) << l.error().message;
    for (const EnvLayout& out : {latlong(32, 16), latlong(32, 16, LatLongConvention::OpenExr),
                                 EnvLayout{Layout::HCross, LatLongConvention::Gltf, 32, 24},
                                 EnvLayout{Layout::VCross, LatLongConvention::Gltf, 24, 32},
                                 EnvLayout{Layout::Cube3x2, LatLongConvention::Gltf, 24, 16},
                                 EnvLayout{Layout::ExrCube, LatLongConvention::Gltf, 8, 48},
                                 EnvLayout{Layout::Faces, LatLongConvention::Gltf, 8, 8},
                                 EnvLayout{Layout::Angular, LatLongConvention::Gltf, 16, 16}}) {
        Result<IrradianceMap> ms = shIrradianceMap(*l, out);
        Result<IrradianceMap> mx = exactIrradianceMap(in, rgb.data(), out);
        ASSERT_TRUE(ms && mx) << layoutName(out.layout);
        std::vector<glm::dvec3> dirs;
        std::vector<double> omega;
        layoutDirections(out, dirs, omega);
        const double e_max = kPi + 2 * kPi / 3 * glm::length(b);
        double err_sh = 0.0, err_exact = 0.0;
        for (size_t k = 0; k < dirs.size(); ++k) {
            if (omega[k] <= 0.0) continue;
            const double e = kPi + 2 * kPi / 3 * glm::dot(b, dirs[k]);
            err_sh = std::max(err_sh, std::abs(ms->rgb[k * 3 + 1] - e));
            err_exact = std::max(err_exact, std::abs(mx->rgb[k * 3 + 1] - e));
        }
        EXPECT_LT(err_sh / e_max, kTol) << layoutName(out.layout);
        EXPECT_LT(err_exact / e_max, kTol) << layoutName(out.layout);
    }
}

// The lower bound of the exact method's memory (docs/irradiance.md#memory): per input texel the
// float RGB pixel, a dvec3 direction and a double solid angle, and six float samples / N^2.
TEST(IrradianceMemory, ExactBytesCountInputAndOutputTexels) {
    const EnvLayout in{Layout::LatLong, LatLongConvention::Gltf, 1024, 512};
    const EnvLayout out{Layout::LatLong, LatLongConvention::Gltf, 128, 64};
    EXPECT_EQ(exactIrradianceBytes(in, out, 1), 1024LL * 512 * (12 + 24 + 8 + 24) + 128LL * 64 * 100);
    EXPECT_EQ(exactIrradianceBytes(in, out, 4), 1024LL * 512 * 44 + 1024LL * 512 * 24 / 16 + 128LL * 64 * 100);
    const EnvLayout faces{Layout::Faces, LatLongConvention::Gltf, 256, 256};
    EXPECT_EQ(exactIrradianceBytes(faces, out, 1), 6LL * 256 * 256 * 68 + 128LL * 64 * 100);
    // saturates instead of overflowing
    const EnvLayout huge{Layout::LatLong, LatLongConvention::Gltf, 1 << 30, 1 << 29};
    EXPECT_GT(exactIrradianceBytes(huge, out, 1), 0);
}

// ---------------------------------------------------------------------------------------------
// The hierarchical sum (exactIrradiance) against the full sum in double (docs/irradiance.md#exact-method)

using test::worstTreeError;

// Random normals plus the axes and the diagonals (normals exactly on block boundaries of cubes).
std::vector<glm::dvec3> testNormals(int count, unsigned seed) {
    std::vector<glm::dvec3> n;
    for (int a = 0; a < 3; ++a)
        for (double sgn : {1.0, -1.0}) {
            glm::dvec3 v(0.0);
            v[a] = sgn;
            n.push_back(v);
        }
    n.push_back(glm::normalize(glm::dvec3(1, 1, 1)));
    n.push_back(glm::normalize(glm::dvec3(-1, 1, -1)));
    n.push_back(glm::normalize(glm::dvec3(1, 0, 1)));
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    while (int(n.size()) < count) n.push_back(glm::normalize(glm::dvec3(g(rng), g(rng), g(rng))));
    return n;
}

// A map with smooth variation, a bright spot and a black region, on any layout.
std::vector<float> testMap(const EnvLayout& env, unsigned seed) {
    std::vector<glm::dvec3> dirs;
    std::vector<double> omega;
    layoutDirections(env, dirs, omega);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> rgb(dirs.size() * 3);
    const glm::dvec3 sun = glm::normalize(glm::dvec3(0.3, 0.8, -0.5));
    for (size_t k = 0; k < dirs.size(); ++k) {
        const glm::dvec3& d = dirs[k];
        const double spot = glm::dot(d, sun) > 0.995 ? 5000.0 : 0.0;
        const double black = d.y < -0.6 ? 0.0 : 1.0;
        for (int c = 0; c < 3; ++c) rgb[k * 3 + c] = float(black * (0.2 + u(rng) + 0.5 * d[c]) + spot);
    }
    return rgb;
}

struct TreeCase {
    EnvLayout layout;
    int prefilter;
};

class IrradianceTree : public ::testing::TestWithParam<TreeCase> {};

TEST_P(IrradianceTree, EqualsTheFullSumWithin1e9) {
    const TreeCase& tc = GetParam();
    const std::vector<float> rgb = testMap(tc.layout, 5);
    ExactOptions opt;
    opt.prefilter = tc.prefilter;
    opt.transform = frameTransform(FrameOptions{false, 30.0, std::nullopt, false});
    Result<CosineSamples> s = cosineSamples(tc.layout, rgb.data(), opt);
    ASSERT_TRUE(s) << s.error().message;
    std::vector<glm::dvec3> normals = testNormals(300, 9);
    std::vector<double> unused;
    std::vector<glm::dvec3> grid;
    layoutDirections(latlong(32, 16), grid, unused);
    normals.insert(normals.end(), grid.begin(), grid.end());
    EXPECT_LT(worstTreeError(*s, normals), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Layouts, IrradianceTree,
                         ::testing::Values(TreeCase{latlong(256, 128), 1},
                                           TreeCase{latlong(256, 128, LatLongConvention::OpenExr), 1},
                                           TreeCase{EnvLayout{Layout::HCross, LatLongConvention::Gltf, 96, 72}, 1},
                                           TreeCase{EnvLayout{Layout::VCross, LatLongConvention::Gltf, 72, 96}, 1},
                                           TreeCase{EnvLayout{Layout::HStrip, LatLongConvention::Gltf, 144, 24}, 1},
                                           TreeCase{EnvLayout{Layout::VStrip, LatLongConvention::Gltf, 24, 144}, 1},
                                           TreeCase{EnvLayout{Layout::Cube3x2, LatLongConvention::Gltf, 72, 48}, 1},
                                           TreeCase{EnvLayout{Layout::Faces, LatLongConvention::Gltf, 24, 24}, 1},
                                           TreeCase{EnvLayout{Layout::ExrCube, LatLongConvention::Gltf, 24, 144}, 1},
                                           TreeCase{EnvLayout{Layout::Angular, LatLongConvention::Gltf, 96, 96}, 1},
                                           TreeCase{EnvLayout{Layout::MirrorBall, LatLongConvention::Gltf, 96, 96}, 1},
                                           TreeCase{latlong(256, 128), 4}));

// The normals of real outputs, walked in groups of neighbours: every texel of a faces output (its
// face seams split groups) and of a lat-long output (its pole rows: many normals in a few key
// cells), on a lat-long and a cube input.
TEST(IrradianceTreeSamples, OutputTexelsOfFacesAndLatLongOutputs) {
    std::vector<glm::dvec3> normals, more;
    std::vector<double> unused;
    layoutDirections(EnvLayout{Layout::Faces, LatLongConvention::Gltf, 12, 12}, normals, unused);
    layoutDirections(latlong(48, 24), more, unused);
    normals.insert(normals.end(), more.begin(), more.end());
    for (const EnvLayout& in : {latlong(256, 128), EnvLayout{Layout::Faces, LatLongConvention::Gltf, 40, 40}}) {
        const std::vector<float> rgb = testMap(in, 3);
        Result<CosineSamples> s = cosineSamples(in, rgb.data());
        ASSERT_TRUE(s);
        EXPECT_LT(worstTreeError(*s, normals), 1e-9) << layoutName(in.layout);
    }
}

// A normal's result is the same bits whatever the other normals (its group's neighbours, their
// number, zero-length normals among them) and whatever the thread count.
TEST(IrradianceTreeSamples, ANormalsResultDependsOnNothingElse) {
    const EnvLayout in = latlong(128, 64);
    const std::vector<float> rgb = testMap(in, 6);
    Result<CosineSamples> s = cosineSamples(in, rgb.data());
    ASSERT_TRUE(s);
    std::vector<glm::dvec3> normals = testNormals(61, 12);
    normals[17] = glm::dvec3(0.0);
    ExecOptions one, two, three;
    one.threads = 1, two.threads = 2, three.threads = 3;
    const std::vector<glm::dvec3> all = exactIrradiance(*s, normals, one);
    EXPECT_EQ(exactIrradiance(*s, normals, two), all);
    EXPECT_EQ(exactIrradiance(*s, normals, three), all);
    EXPECT_EQ(all[17], glm::dvec3(0.0));
    for (size_t k = 0; k < normals.size(); k += 5) EXPECT_EQ(exactIrradiance(*s, {normals[k]}, one)[0], all[k]) << k;
    std::vector<glm::dvec3> reversed(normals.rbegin(), normals.rend());
    const std::vector<glm::dvec3> back = exactIrradiance(*s, reversed, two);
    for (size_t k = 0; k < normals.size(); ++k) EXPECT_EQ(back[normals.size() - 1 - k], all[k]) << k;
    for (size_t count = 1; count <= 9; ++count) {
        const std::vector<glm::dvec3> head(normals.begin() + 20, normals.begin() + 20 + count);
        const std::vector<glm::dvec3> e = exactIrradiance(*s, head, one);
        for (size_t k = 0; k < count; ++k) EXPECT_EQ(e[k], all[20 + k]) << count << " " << k;
    }
}

// Samples that are not texels: random directions (some exactly opposite, some zero vectors) with
// weights of both signs, and a set smaller than one leaf.
TEST(IrradianceTreeSamples, ArbitrarySamplesAndTinySets) {
    std::mt19937 rng(4);
    std::normal_distribution<double> g;
    std::uniform_real_distribution<double> u(-1.0, 3.0);
    CosineSamples s;
    auto push = [&](glm::dvec3 a, double w) {
        s.ax.push_back(float(a.x)), s.ay.push_back(float(a.y)), s.az.push_back(float(a.z));
        s.wr.push_back(float(w)), s.wg.push_back(float(2.0 * w)), s.wb.push_back(float(w * w));
    };
    for (int k = 0; k < 5000; ++k) {
        const glm::dvec3 a = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng))) * (0.9 + 0.1 * u(rng) / 3.0);
        push(a, u(rng));
        if (k % 97 == 0) push(-a, u(rng));
        if (k % 501 == 0) push(glm::dvec3(0.0), u(rng));
    }
    const std::vector<glm::dvec3> normals = testNormals(400, 2);
    EXPECT_LT(worstTreeError(s, normals), 1e-9);
    CosineSamples tiny;
    tiny.ax = {0.0f, 0.5f, -0.6f}, tiny.ay = {1.0f, 0.5f, 0.0f}, tiny.az = {0.0f, 0.0f, 0.8f};
    tiny.wr = tiny.wg = tiny.wb = {1.0f, 2.0f, 3.0f};
    EXPECT_LT(worstTreeError(tiny, normals), 1e-9);
    CosineSamples none;
    for (const glm::dvec3& e : exactIrradiance(none, normals)) EXPECT_EQ(e, glm::dvec3(0.0));
}

// The float full sum (the reference path) and the tree agree to the float rounding of the former.
TEST(IrradianceTreeSamples, AgreesWithTheFloatFullSum) {
    const EnvLayout in = latlong(512, 256);
    const std::vector<float> rgb = testMap(in, 8);
    Result<CosineSamples> s = cosineSamples(in, rgb.data());
    ASSERT_TRUE(s);
    std::vector<glm::dvec3> normals;
    std::vector<double> unused;
    layoutDirections(latlong(64, 32), normals, unused);
    const std::vector<glm::dvec3> a = exactIrradiance(*s, normals), b = exactIrradianceFullSum(*s, normals);
    double max_b = 0.0, max_d = 0.0;
    for (size_t k = 0; k < normals.size(); ++k)
        for (int c = 0; c < 3; ++c) {
            max_b = std::max(max_b, std::abs(b[k][c]));
            max_d = std::max(max_d, std::abs(a[k][c] - b[k][c]));
        }
    EXPECT_LT(max_d / max_b, 1e-6);
}

}  // namespace
}  // namespace probe
