// SPDX-License-Identifier: Apache-2.0
#include <probe/sh.h>

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "core/quadrature_impl.h"

namespace probe {
namespace {

constexpr double kPi = std::numbers::pi;
// Double-precision identities: a few ulps of accumulated rounding.
constexpr double kRoundingTol = 1e-13;

glm::dvec3 randomUnit(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    return glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
}

ShCoeffs randomCoeffs(int order, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    ShCoeffs c = ShCoeffs::zero(order);
    for (auto& v : c.rgb) v = glm::dvec3(u(rng), u(rng), u(rng));
    return c;
}

// Independent oracle: Y_lm from std::assoc_legendre (which includes the Condon-Shortley phase
// (-1)^m, removed here) and trigonometric angles.
double slowY(int l, int m, const glm::dvec3& d) {
    const double theta = std::acos(std::clamp(d.z, -1.0, 1.0)), phi = std::atan2(d.y, d.x);
    const int am = std::abs(m);
    double ratio = 1.0;
    for (int f = l - am + 1; f <= l + am; ++f) ratio /= f;
    const double k = std::sqrt((2.0 * l + 1.0) / (4.0 * kPi) * ratio);
    // std::assoc_legendre omits the Condon-Shortley phase already (C++17 [sf.cmath.assoc_legendre]).
    const double p = std::assoc_legendre(l, am, std::cos(theta));
    if (m == 0) return k * p;
    return std::numbers::sqrt2 * k * p * (m > 0 ? std::cos(am * phi) : std::sin(am * phi));
}

TEST(Sh, HardCodedOrder2EqualsRecurrence) {
    std::mt19937 rng(1);
    for (int k = 0; k < 1000; ++k) {
        const glm::dvec3 d = randomUnit(rng);
        double a[9], b[9];
        shBasisOrder2(d, a);
        shBasis(2, d, b);
        for (int i = 0; i < 9; ++i) EXPECT_NEAR(a[i], b[i], kRoundingTol);
    }
    // The 6-digit published constants (three.js / Ramamoorthi-Hanrahan).
    double y[9];
    shBasisOrder2({0, 0, 1}, y);
    EXPECT_NEAR(y[0], 0.282095, 5e-7);
    EXPECT_NEAR(y[2], 0.488603, 5e-7);
    EXPECT_NEAR(y[6], 0.315392 * 2, 1e-6);
}

TEST(Sh, RecurrenceEqualsIndependentOracleToOrder8) {
    std::mt19937 rng(2);
    for (int k = 0; k < 200; ++k) {
        const glm::dvec3 d = randomUnit(rng);
        double y[shCoeffCount(kMaxShOrder)];
        shBasis(kMaxShOrder, d, y);
        for (int l = 0; l <= kMaxShOrder; ++l)
            for (int m = -l; m <= l; ++m) EXPECT_NEAR(y[shIndex(l, m)], slowY(l, m, d), 1e-12) << l << " " << m;
    }
}

TEST(Sh, IrradianceFactors) {
    EXPECT_DOUBLE_EQ(irradianceFactor(0), kPi);
    EXPECT_DOUBLE_EQ(irradianceFactor(1), 2.0 * kPi / 3.0);
    EXPECT_DOUBLE_EQ(irradianceFactor(2), kPi / 4.0);
    EXPECT_EQ(irradianceFactor(3), 0.0);
    EXPECT_NEAR(irradianceFactor(4), -kPi / 24.0, 1e-15);
    EXPECT_NEAR(irradianceFactor(6), kPi / 64.0, 1e-15);
    EXPECT_EQ(irradianceFactor(7), 0.0);
    // A_l = 2 pi ∫_0^1 P_l(t) t dt (the clamped-cosine kernel), checked for l <= 8 by a
    // 16-point Gauss-Legendre rule (exact for these polynomials of degree <= 9).
    const auto& gl = gaussLegendre(16);
    for (int l = 0; l <= 8; ++l) {
        double s = 0.0;
        for (size_t k = 0; k < gl.x.size(); ++k) {
            const double t = 0.5 * (gl.x[k] + 1.0);
            s += 0.5 * gl.w[k] * std::legendre(l, t) * t;
        }
        EXPECT_NEAR(irradianceFactor(l), 2.0 * kPi * s, 1e-14) << l;
    }
}

TEST(Sh, RamamoorthiHanrahanConstants) {
    const auto c = rhConstants();
    // The paper's values were rounded from 6-digit intermediates (c2, c3 differ from the exact
    // products in the 6th digit: 0.5116634, 0.7431239), hence 2e-6 and not 5e-7.
    const double published[5] = {0.429043, 0.511664, 0.743125, 0.886227, 0.247708};
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(c[i], published[i], 2e-6) << "c" << i + 1;
    // The exact products themselves.
    EXPECT_NEAR(c[3], std::sqrt(kPi) / 2.0, 1e-16);
    EXPECT_NEAR(c[1], (2.0 * kPi / 3.0) * std::sqrt(3.0 / (4.0 * kPi)) / 2.0, 1e-16);
}

TEST(Sh, MatricesEqualShIrradiance) {
    std::mt19937 rng(3);
    const ShCoeffs L = randomCoeffs(2, rng);
    const IrradianceMatrices m = irradianceMatrices(L);
    const ShCoeffs E = irradianceFromRadiance(L);
    for (int k = 0; k < 100; ++k) {
        const glm::dvec3 n = randomUnit(rng);
        const glm::dvec3 a = evalMatrices(m, n), b = evalSh(E, n);
        for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(a[ch], b[ch], kRoundingTol);
    }
    for (int ch = 0; ch < 3; ++ch)
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) EXPECT_EQ(m.m[ch][c][r], m.m[ch][r][c]);
}

TEST(Sh, WindowsMatchTheirDefinitions) {
    EXPECT_EQ(windowFactor(Window::None, 5, 3), 1.0);
    EXPECT_DOUBLE_EQ(windowFactor(Window::Hann, 1, 3), 0.75);
    EXPECT_DOUBLE_EQ(windowFactor(Window::Hann, 2, 3), 0.25);
    EXPECT_EQ(windowFactor(Window::Hann, 3, 3), 0.0);
    EXPECT_NEAR(windowFactor(Window::Lanczos, 1, 3), std::sin(kPi / 3) / (kPi / 3), 1e-15);
    EXPECT_NEAR(windowFactor(Window::Sinc4, 2, 4), std::pow(std::sin(kPi / 2) / (kPi / 2), 4), 1e-15);
    EXPECT_EQ(windowFactor(Window::Sinc4, 0, 4), 1.0);
    EXPECT_EQ(windowFactor(Window::Lanczos, 4, 3.5), 0.0);
}

TEST(Sh, QuadricMinimumMatchesDenseSearch) {
    std::mt19937 rng(4);
    for (int trial = 0; trial < 50; ++trial) {
        ShCoeffs L = randomCoeffs(2, rng);
        const IrradianceMatrices m = irradianceMatrices(L);
        const double exact = quadricMinOnSphere(m.m[0]);
        double sampled = 1e300;
        // Fibonacci sphere, 200k points: the sampled minimum is >= the exact one, and close.
        const int n = 200000;
        for (int k = 0; k < n; ++k) {
            const double z = 1.0 - 2.0 * (k + 0.5) / n, r = std::sqrt(1 - z * z), p = k * kPi * (3.0 - std::sqrt(5.0));
            sampled = std::min(sampled, evalMatrices(m, {r * std::cos(p), r * std::sin(p), z}).x);
        }
        EXPECT_LE(exact, sampled + 1e-12);
        EXPECT_NEAR(exact, sampled, 2e-4);
    }
    // Hard case: A = diag(1,1,1)-like with b = 0: the minimum is lambda_min + c.
    glm::dmat4 iso(0.0);
    iso[0][0] = 2, iso[1][1] = 3, iso[2][2] = 2, iso[3][3] = -1;
    EXPECT_NEAR(quadricMinOnSphere(iso), 1.0, 1e-14);
}

TEST(Sh, AutoWindowIsNonNegativeAndMaximal) {
    // A sun-like delta lobe: strong ringing makes the unwindowed SH irradiance negative.
    const glm::dvec3 sun = glm::normalize(glm::dvec3(0.3, 0.8, 0.2));
    ShCoeffs L = ShCoeffs::zero(2);
    double y[9];
    shBasisOrder2(sun, y);
    for (int i = 0; i < 9; ++i) L.rgb[i] = glm::dvec3(10.0 * y[i]);  // a delta of power 10
    L.rgb[0] += glm::dvec3(0.05 * 2 * std::sqrt(kPi));               // faint sky
    const IrradianceMatrices raw = irradianceMatrices(L);
    ASSERT_LT(quadricMinOnSphere(raw.m[0]), 0.0);
    const WindowChoice w = resolveWindow(L, Window::Auto, std::nullopt);
    EXPECT_EQ(w.window, Window::Sinc4);
    EXPECT_GE(w.cutoff, 3.0);
    EXPECT_LE(w.cutoff, 64.0);
    const IrradianceMatrices win = irradianceMatrices(applyWindow(L, w));
    EXPECT_GE(quadricMinOnSphere(win.m[0]), 0.0);
    const IrradianceMatrices wider = irradianceMatrices(applyWindow(L, {Window::Sinc4, w.cutoff + 2e-3}));
    EXPECT_LT(quadricMinOnSphere(wider.m[0]), 0.0);
    // A furnace needs no window: the largest cutoff is chosen.
    ShCoeffs F = ShCoeffs::zero(2);
    F.rgb[0] = glm::dvec3(2 * std::sqrt(kPi));
    EXPECT_EQ(resolveWindow(F, Window::Auto, std::nullopt).cutoff, 64.0);
    // Default cutoffs are order + 1.
    EXPECT_EQ(resolveWindow(F, Window::Hann, std::nullopt).cutoff, 3.0);
    EXPECT_EQ(resolveWindow(F, Window::Hann, 5.0).cutoff, 5.0);
}

TEST(Sh, BandRotationsAreExact) {
    std::mt19937 rng(5);
    const ShCoeffs c = randomCoeffs(kMaxShOrder, rng);
    const glm::dmat3 rots[] = {
        glm::mat3_cast(glm::normalize(glm::dquat(0.3, -0.5, 0.7, 0.2))),
        glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 0)),   // reflection y <-> z
        glm::dmat3(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)),  // flip x
    };
    for (const glm::dmat3& r : rots) {
        const ShCoeffs rc = rotateSh(c, r);
        for (int k = 0; k < 50; ++k) {
            const glm::dvec3 d = randomUnit(rng);
            // Light that arrived from d arrives from R d.
            const glm::dvec3 a = evalSh(rc, r * d), b = evalSh(c, d);
            EXPECT_NEAR(a.x, b.x, 1e-11);
            EXPECT_NEAR(a.z, b.z, 1e-11);
        }
    }
    // Composition: rotate by A then B equals rotate by BA.
    const ShCoeffs ab = rotateSh(rotateSh(c, rots[0]), rots[1]);
    const ShCoeffs ba = rotateSh(c, rots[1] * rots[0]);
    for (size_t i = 0; i < c.rgb.size(); ++i) EXPECT_NEAR(ab.rgb[i].y, ba.rgb[i].y, 1e-12);
}

}  // namespace
}  // namespace probe
