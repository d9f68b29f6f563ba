// SPDX-License-Identifier: Apache-2.0
// The exact method by rows of a gltf lat-long map (docs/irradiance.md#lat-long-rows) against an
// independent brute force over every texel in long double, and against the horizon tree.
#include "sh/irradiance_rows.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace probe {
namespace {

using Real = long double;
constexpr Real kPiL = 3.141592653589793238462643383279502884L;

// The mean direction and solid angle of texel (i, j) of a W x H gltf lat-long map, from the
// integrals of d = (sin t cos p, cos t, sin t sin p) over the cell, written out here afresh.
void cell(int w, int h, int i, int j, Real a[3], Real& omega) {
    const Real t0 = kPiL * j / h, t1 = kPiL * (j + 1) / h;
    const Real p0 = 2 * kPiL * (Real(i) / w - 0.5L), p1 = 2 * kPiL * (Real(i + 1) / w - 0.5L);
    const Real s2 = 0.5L * (t1 - t0) - 0.25L * (std::sin(2 * t1) - std::sin(2 * t0));    // int sin^2 t dt
    const Real sc = 0.5L * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0));  // int sin t cos t dt
    omega = (std::cos(t0) - std::cos(t1)) * (p1 - p0);
    a[0] = s2 * (std::sin(p1) - std::sin(p0)) / omega;
    a[1] = sc * (p1 - p0) / omega;
    a[2] = s2 * (std::cos(p0) - std::cos(p1)) / omega;
}

// sum over texels of L Omega max(0, n . T a) and the same with |L| (the scale of the bound).
void bruteForce(const EnvLayout& env, const std::vector<float>& rgb, const glm::dmat3& t, const glm::dvec3& n,
                glm::dvec3& e, glm::dvec3& scale) {
    Real acc[3] = {0, 0, 0}, mag[3] = {0, 0, 0};
    const glm::dvec3 m = glm::transpose(t) * n;
    for (int j = 0; j < env.height; ++j)
        for (int i = 0; i < env.width; ++i) {
            Real a[3], omega;
            cell(env.width, env.height, i, j, a, omega);
            const Real d = Real(m.x) * a[0] + Real(m.y) * a[1] + Real(m.z) * a[2];
            if (!(d > 0)) continue;
            const float* p = &rgb[(size_t(j) * env.width + i) * 3];
            for (int c = 0; c < 3; ++c) {
                const Real l = std::isfinite(p[c]) && std::isfinite(p[0] + p[1] + p[2]) ? Real(p[c]) : 0;
                acc[c] += l * omega * d;
                mag[c] += std::abs(l) * omega * d;
            }
        }
    e = glm::dvec3(double(acc[0]), double(acc[1]), double(acc[2]));
    scale = glm::dvec3(double(mag[0]), double(mag[1]), double(mag[2]));
}

// A map with smooth variation, a one-texel sun, a black band and negative texels.
std::vector<float> rowsMap(const EnvLayout& env, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.1f, 1.0f);
    std::vector<float> rgb(size_t(env.width) * env.height * 3);
    for (int j = 0; j < env.height; ++j)
        for (int i = 0; i < env.width; ++i)
            for (int c = 0; c < 3; ++c)
                rgb[(size_t(j) * env.width + i) * 3 + c] = j > env.height * 3 / 4 ? 0.0f : u(rng) + 0.3f * c;
    for (int c = 0; c < 3; ++c) rgb[(size_t(env.height / 5) * env.width + env.width / 3) * 3 + c] = 5000.0f;
    return rgb;
}

// The axes, the diagonals, normals in the equatorial plane and next to the poles, random ones.
std::vector<glm::dvec3> rowsNormals(unsigned seed) {
    std::vector<glm::dvec3> n = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    n.push_back(glm::normalize(glm::dvec3(1, 1, 1)));
    n.push_back(glm::normalize(glm::dvec3(1, 0, 1)));
    n.push_back(glm::normalize(glm::dvec3(1e-9, 1, 0)));
    n.push_back(glm::normalize(glm::dvec3(0.3, -1e-12, -0.7)));
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    while (n.size() < 200) n.push_back(glm::normalize(glm::dvec3(g(rng), g(rng), g(rng))));
    return n;
}

double worstRowsError(const EnvLayout& env, const std::vector<float>& rgb, const ExactOptions& opt) {
    EXPECT_TRUE(detail::LatLongRows::applies(env, opt));
    const detail::LatLongRows rows(env, rgb.data(), opt);
    // Where E is 0 up to rounding (a normal at right angles to every texel's mean direction, as
    // (1, 0, 0) on a 2 x 1 map) the bound is relative to 1e-3 of the map's energy (sum |L| Omega),
    // after docs/conventions.md#errors-where-values-reach-zero.
    glm::dvec3 ref, energy(0.0);
    for (int j = 0; j < env.height; ++j)
        for (int i = 0; i < env.width; ++i) {
            Real a[3], omega;
            cell(env.width, env.height, i, j, a, omega);
            for (int c = 0; c < 3; ++c) energy[c] += std::abs(rgb[(size_t(j) * env.width + i) * 3 + c]) * double(omega);
        }
    double worst = 0;
    for (const glm::dvec3& n : rowsNormals(3)) {
        glm::dvec3 scale;
        bruteForce(env, rgb, opt.transform, n, ref, scale);
        const glm::dvec3 e = rows.irradiance(n);
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(e[c] - ref[c]) / std::max(scale[c], 1e-3 * energy[c]));
    }
    return worst;
}

TEST(IrradianceRows, EqualTheBruteForceWithin1e12) {
    for (const auto& [w, h] : {std::pair{64, 32}, {33, 17}, {256, 128}, {4, 2}, {2, 1}}) {
        const EnvLayout env{Layout::LatLong, LatLongConvention::Gltf, w, h};
        const auto rgb = rowsMap(env, 7);
        ExactOptions opt;
        EXPECT_LT(worstRowsError(env, rgb, opt), 1e-12) << w << "x" << h;
        FrameOptions fr;
        fr.rotate_y_deg = 37;
        fr.rotate = glm::angleAxis(0.4, glm::normalize(glm::dvec3(1, 2, -0.5)));
        fr.flip_x = true;
        opt.transform = frameTransform(fr);
        EXPECT_LT(worstRowsError(env, rgb, opt), 1e-12) << w << "x" << h << " turned";
    }
}

TEST(IrradianceRows, NonFiniteTexelsCountAsZero) {
    const EnvLayout env{Layout::LatLong, LatLongConvention::Gltf, 32, 16};
    auto rgb = rowsMap(env, 2);
    rgb[3 * 40 + 1] = NAN;
    rgb[3 * 100] = INFINITY;
    ExactOptions opt;
    opt.nonfinite = NonfinitePolicy::Zero;
    EXPECT_LT(worstRowsError(env, rgb, opt), 1e-12);
}

TEST(IrradianceRows, AgreeWithTheTreeToFloatSamples) {
    // The tree sums float samples (docs/irradiance.md#exact-method); the rows, the double geometry.
    const EnvLayout env{Layout::LatLong, LatLongConvention::Gltf, 128, 64};
    const auto rgb = rowsMap(env, 5);
    ExactOptions opt;
    opt.transform = frameTransform(FrameOptions{false, 30.0, std::nullopt, false});
    const detail::LatLongRows rows(env, rgb.data(), opt);
    Result<CosineSamples> s = cosineSamples(env, rgb.data(), opt);
    ASSERT_TRUE(s);
    const std::vector<glm::dvec3> normals = rowsNormals(5);
    const std::vector<glm::dvec3> tree = exactIrradiance(*s, normals);
    for (size_t k = 0; k < normals.size(); ++k) {
        glm::dvec3 ref, scale;
        bruteForce(env, rgb, opt.transform, normals[k], ref, scale);
        const glm::dvec3 e = rows.irradiance(normals[k]);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(e[c], tree[k][c], 1e-6 * scale[c]) << k;
    }
}

TEST(IrradianceRows, BlockedPrefixSums) {
    // An input wider than the prefix budget keeps sums every few texels: the same result.
    const EnvLayout env{Layout::LatLong, LatLongConvention::Gltf, 16384, 4};
    std::vector<float> rgb(size_t(16384) * 4 * 3);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (float& v : rgb) v = u(rng);
    const detail::LatLongRows rows(env, rgb.data(), ExactOptions{});
    for (const glm::dvec3& n : {glm::dvec3(1, 0, 0), glm::normalize(glm::dvec3(0.2, 0.5, -1))}) {
        glm::dvec3 ref, scale;
        bruteForce(env, rgb, glm::dmat3(1.0), n, ref, scale);
        const glm::dvec3 e = rows.irradiance(n);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(e[c], ref[c], 1e-12 * scale[c]);
    }
}

TEST(IrradianceRows, AppliesToFullResolutionGltfLatLongOnly) {
    ExactOptions opt;
    EXPECT_TRUE(detail::LatLongRows::applies({Layout::LatLong, LatLongConvention::Gltf, 8, 4}, opt));
    EXPECT_FALSE(detail::LatLongRows::applies({Layout::LatLong, LatLongConvention::OpenExr, 8, 4}, opt));
    EXPECT_FALSE(detail::LatLongRows::applies({Layout::HCross, {}, 8, 6}, opt));
    opt.prefilter = 2;
    EXPECT_FALSE(detail::LatLongRows::applies({Layout::LatLong, LatLongConvention::Gltf, 8, 4}, opt));
    opt.prefilter = 1;
    opt.transform = glm::dmat3(2.0);
    EXPECT_FALSE(detail::LatLongRows::applies({Layout::LatLong, LatLongConvention::Gltf, 8, 4}, opt));
}

}  // namespace
}  // namespace probe
