// SPDX-License-Identifier: Apache-2.0
// GL-vs-CPU tests of probeview's renderer (label `render`): what the GL shaders compute equals
// what the CPU computes from the same inputs.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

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

#define REQUIRE_GL()                                                     \
    do {                                                                 \
        if (!context()) GTEST_SKIP() << "no OSMesa core-profile context"; \
    } while (0)

// Radiance SH coefficients of a lopsided sky (a bright region toward +X+Y over a dim ground),
// made up for the test; the matrices are built from them with the exact RH constants.
ShLighting testLighting() {
    const double pi = std::numbers::pi;
    const glm::dvec3 L[9] = {{2.0, 1.8, 1.5},  {0.9, 0.8, 0.7},   {-0.3, -0.2, -0.1}, {0.6, 0.5, 0.4},  {0.25, 0.2, 0.15},
                             {-0.1, 0.05, 0.1}, {0.12, 0.1, 0.08}, {0.07, -0.04, 0.02}, {-0.2, -0.15, -0.1}};
    // c1..c5 as products of A_l and the basis constants (SPEC 1.3; 6-digit values 0.429043 ...).
    const double c1 = (pi / 4.0) * std::sqrt(15.0 / (16.0 * pi));  // A2 * k22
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

// The CPU oracles agree with each other (same radiance, two forms of E): a check of the oracle.
TEST(ProbeviewRender, CpuMatricesEqualSh9) {
    ShLighting sh = testLighting();
    for (int i = 0; i < 100; ++i) {
        double t = std::acos(1.0 - 2.0 * (i + 0.5) / 100.0), p = 2.39996323 * i;
        glm::dvec3 n(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
        glm::dvec3 a = evalLighting(sh, n), b = evalLightingSh9(sh, n);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-12);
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
    constexpr double kTolRelMax = 1e-5;  // SPEC issue 5: |dE| <= 1e-5 max E on every covered pixel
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
