// SPDX-License-Identifier: Apache-2.0
// BRDF lookup tables against an independent integration over l (not over sampled h), and
// their known limits.
#include <probe/specular.h>

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace probe {
namespace {

constexpr double kPi = std::numbers::pi;
// The bound for the tables against numerical integration.
constexpr double kLutBound = 1e-3;

// The integrand over l for each kind and channel, written from the BRDF (D G / (4 n.l n.v) times
// n.l, with Fresnel split into F0 and 1 parts), not from the estimator the table uses.
glm::dvec2 integrand(BrdfLutKind kind, const glm::dvec3& v, const glm::dvec3& l, double alpha) {
    const double nv = v.z, nl = l.z;
    if (nl <= 0) return glm::dvec2(0.0);
    const glm::dvec3 h = glm::normalize(v + l);
    const double nh = h.z, vh = glm::dot(v, h), a2 = alpha * alpha;
    if (kind == BrdfLutKind::Charlie) {
        const double inv = 1.0 / alpha, sin2 = 1.0 - nh * nh;
        const double d = (2.0 + inv) * std::pow(std::max(sin2, 0.0), 0.5 * inv) / (2 * kPi);
        return {d * nl / (4.0 * (nl + nv - nl * nv)), 0.0};
    }
    const double q = nh * nh * (a2 - 1.0) + 1.0;
    const double d = a2 / (kPi * q * q);
    double g;
    if (kind == BrdfLutKind::Ggx) {
        const double k = alpha / 2;
        g = (nv / (nv * (1 - k) + k)) * (nl / (nl * (1 - k) + k));
    } else {
        // Height-correlated Smith: G = 1 / (1 + Lambda(v) + Lambda(l)).
        auto lambda = [&](double c) { return 0.5 * (std::sqrt(1.0 + a2 * (1.0 - c * c) / (c * c)) - 1.0); };
        g = 1.0 / (1.0 + lambda(nv) + lambda(nl));
    }
    const double brdf = d * g / (4.0 * nl * nv) * nl;
    const double fc = std::pow(1.0 - vh, 5.0);
    if (kind == BrdfLutKind::Ggx) return {(1.0 - fc) * brdf, fc * brdf};
    return {fc * brdf, brdf};
}

// Composite midpoint rule over the hemisphere of l in (cos theta, phi).
glm::dvec2 integrate(BrdfLutKind kind, double nv, double roughness) {
    const glm::dvec3 v(std::sqrt(1 - nv * nv), 0, nv);
    const double alpha = roughness * roughness;
    const int nt = 1500, np = 1500;
    glm::dvec2 s(0.0);
    for (int a = 0; a < nt; ++a) {
        const double ct = (a + 0.5) / nt, st = std::sqrt(1 - ct * ct);
        for (int b = 0; b < np; ++b) {
            const double p = kPi * (b + 0.5) / np;  // symmetric in phi: half the circle, twice
            s += integrand(kind, v, glm::dvec3(st * std::cos(p), st * std::sin(p), ct), alpha);
        }
    }
    return s * (2.0 * kPi / np) * (1.0 / nt);
}

TEST(BrdfLut, AgainstIntegrationOverL) {
    for (BrdfLutKind kind : {BrdfLutKind::Ggx, BrdfLutKind::GgxMultiscatter, BrdfLutKind::Charlie})
        for (double r : {0.3, 0.6, 0.95})
            for (double nv : {0.15, 0.5, 0.9}) {
                const glm::dvec2 got = brdfLutValue(kind, nv, r), ref = integrate(kind, nv, r);
                EXPECT_NEAR(got.x, ref.x, kLutBound) << brdfLutKindName(kind) << " r " << r << " nv " << nv;
                EXPECT_NEAR(got.y, ref.y, kLutBound) << brdfLutKindName(kind) << " r " << r << " nv " << nv;
            }
}

TEST(BrdfLut, SmoothLimit) {
    // r -> 0 at n.v = 1: a perfect mirror, A + B -> 1 (and B -> 0: Fresnel at v.h = 1 is F0).
    const glm::dvec2 g = brdfLutValue(BrdfLutKind::Ggx, 1.0, 1e-3);
    EXPECT_NEAR(g.x + g.y, 1.0, 1e-4);
    EXPECT_NEAR(g.y, 0.0, 1e-4);
    const glm::dvec2 m = brdfLutValue(BrdfLutKind::GgxMultiscatter, 1.0, 1e-3);
    EXPECT_NEAR(m.y, 1.0, 1e-4);
    // The table's first row (r = 0.5/32) at its last column (n.v = 63/64) is close to that limit.
    auto lut = brdfLut(BrdfLutKind::Ggx, 32);
    ASSERT_TRUE(lut.ok());
    EXPECT_NEAR(lut->rg[31 * 2] + lut->rg[31 * 2 + 1], 1.0, 2e-3);
}

TEST(BrdfLut, LayoutAndNames) {
    auto lut = brdfLut(BrdfLutKind::GgxMultiscatter, 8);
    ASSERT_TRUE(lut.ok());
    const glm::dvec2 v = brdfLutValue(BrdfLutKind::GgxMultiscatter, 5.5 / 8, 2.5 / 8);
    EXPECT_FLOAT_EQ(lut->rg[(2 * 8 + 5) * 2], float(v.x));
    EXPECT_FLOAT_EQ(lut->rg[(2 * 8 + 5) * 2 + 1], float(v.y));
    EXPECT_EQ(parseBrdfLutKind("charlie"), BrdfLutKind::Charlie);
    EXPECT_FALSE(parseBrdfLutKind("beckmann").has_value());
    EXPECT_FALSE(brdfLut(BrdfLutKind::Ggx, 0).ok());
}

}  // namespace
}  // namespace probe
