// SPDX-License-Identifier: Apache-2.0
// The SH of the residual of a sun extraction (docs/sun.md#tests): equal to the SH of the sky alone.
#include <probe/sh.h>
#include <probe/sun.h>

#include <cmath>

#include <gtest/gtest.h>

#include "sun_sky.h"

namespace probe {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(SunResidual, ShEqualsTheSkyAlone) {
    for (Layout l : {Layout::LatLong, Layout::HStrip}) {
        const EnvLayout env = l == Layout::LatLong ? EnvLayout{Layout::LatLong, LatLongConvention::Gltf, 1024, 512}
                                                   : EnvLayout{Layout::HStrip, LatLongConvention::Gltf, 1536, 256};
        for (const glm::dvec3& d : {glm::dvec3(1.0, 0.05, 0.03), glm::dvec3(-1.0, 0.3, 0.004),
                                    glm::dvec3(0.02, 1.0, 0.015), glm::dvec3(1.0, 1.0, 1.0)}) {
            const test::SunSky sky = test::makeSunSky(env, glm::normalize(d), 2.0 * kDeg, glm::dvec3(2000.0));
            Result<SunExtraction> x = extractSun(env, sky.map.data(), glm::dmat3(1.0));
            ASSERT_TRUE(x && x->sun);
            ProjectOptions po;
            Result<ShCoeffs> a = projectSh(env, x->residual.data(), po);
            Result<ShCoeffs> b = projectSh(env, sky.sky.data(), po);
            Result<ShCoeffs> full = projectSh(env, sky.map.data(), po);
            ASSERT_TRUE(a && b && full);
            double worst = 0.0, before = 0.0;
            for (int i = 0; i < 9; ++i)
                for (int c = 0; c < 3; ++c) {
                    worst = std::max(worst, std::abs(a->rgb[i][c] - b->rgb[i][c]) / b->rgb[0][c]);
                    before = std::max(before, std::abs(full->rgb[i][c] - b->rgb[i][c]) / b->rgb[0][c]);
                }
            EXPECT_LT(worst, 1e-3) << layoutName(l) << " sun at " << d.x << "," << d.y << "," << d.z;
            EXPECT_GT(before, 0.1);  // the sun itself is far more than the tolerance
        }
    }
}

}  // namespace
}  // namespace probe
