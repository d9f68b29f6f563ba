// SPDX-License-Identifier: Apache-2.0
// The sun as a light (docs/sun.md): extraction from synthetic skies of known sun, the exact split,
// maps without a sun, and the disc's cosine integral against numerical integration.
#include <probe/sun.h>

#include <cmath>

#include <gtest/gtest.h>

#include "sun_sky.h"

namespace probe {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double angleDeg(const glm::dvec3& a, const glm::dvec3& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) / kDeg;
}

struct SunCase {
    const char* name;
    Layout layout;
    glm::dvec3 dir;
};

std::ostream& operator<<(std::ostream& os, const SunCase& c) { return os << c.name; }

EnvLayout layoutOf(Layout l) {
    if (l == Layout::LatLong) return EnvLayout{Layout::LatLong, LatLongConvention::Gltf, 1024, 512};
    return EnvLayout{Layout::HStrip, LatLongConvention::Gltf, 6 * 256, 256};
}

class SunExtract : public ::testing::TestWithParam<SunCase> {};

// docs/sun.md#tests: direction within 0.05 degrees, illuminance within 0.5 %, radius within 5 %,
// original = residual + sun exactly.
TEST_P(SunExtract, FindsTheDiscOfKnownSun) {
    const SunCase& c = GetParam();
    const glm::dvec3 dir = glm::normalize(c.dir);
    const double radius = 2.0 * kDeg;
    const glm::dvec3 radiance(2000.0, 1800.0, 1500.0);
    const EnvLayout env = layoutOf(c.layout);
    const test::SunSky sky = test::makeSunSky(env, dir, radius, radiance);
    Result<SunExtraction> x = extractSun(env, sky.map.data(), glm::dmat3(1.0));
    ASSERT_TRUE(x) << x.error().message;
    ASSERT_TRUE(x->sun) << x->reason;
    const Sun& s = *x->sun;
    EXPECT_LT(angleDeg(s.to_sun, dir), 0.05);
    const glm::dvec3 want = radiance * (2.0 * kPi * (1.0 - std::cos(radius)));
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(s.illuminance[ch] / want[ch], 1.0, 5e-3) << "channel " << ch;
    EXPECT_NEAR(s.angular_radius / radius, 1.0, 0.05);
    EXPECT_NEAR(s.solid_angle, 2.0 * kPi * (1.0 - std::cos(s.angular_radius)), 1e-15);
    EXPECT_GT(s.share, 0.3);
    EXPECT_GT(s.texel_count, 50);
    EXPECT_NEAR(glm::length(s.to_sun), 1.0, 1e-12);
    EXPECT_EQ(s.direction(), -s.to_sun);
    EXPECT_DOUBLE_EQ(s.intensity(), s.illuminance.x);
    EXPECT_DOUBLE_EQ(s.color().x, 1.0);

    // original = residual + sun, exactly in float, texel by texel.
    std::vector<float> sum = x->residual;
    ASSERT_EQ(x->excess.size(), 3 * x->texels.size());
    for (size_t k = 0; k < x->texels.size(); ++k)
        for (int ch = 0; ch < 3; ++ch) {
            const size_t i = size_t(3 * x->texels[k] + ch);
            EXPECT_GE(x->excess[3 * k + ch], 0.0f);
            sum[i] = x->residual[i] + x->excess[3 * k + ch];
        }
    size_t mismatches = 0;
    for (size_t i = 0; i < sum.size(); ++i) mismatches += sum[i] != sky.map[i];
    EXPECT_EQ(mismatches, 0u);
}

INSTANTIATE_TEST_SUITE_P(Skies, SunExtract,
                         ::testing::Values(SunCase{"LatLongMidFace", Layout::LatLong, {1.0, 0.05, 0.03}},
                                           SunCase{"LatLongSeam", Layout::LatLong, {-1.0, 0.3, 0.004}},
                                           SunCase{"LatLongNearPole", Layout::LatLong, {0.02, 1.0, 0.015}},
                                           SunCase{"LatLongCubeCorner", Layout::LatLong, {1.0, 1.0, 1.0}},
                                           SunCase{"CubeMidFace", Layout::HStrip, {1.0, 0.05, 0.03}},
                                           SunCase{"CubeSeamDirection", Layout::HStrip, {-1.0, 0.3, 0.004}},
                                           SunCase{"CubeNearPole", Layout::HStrip, {0.02, 1.0, 0.015}},
                                           SunCase{"CubeCorner", Layout::HStrip, {1.0, 1.0, 1.0}}),
                         [](const ::testing::TestParamInfo<SunCase>& i) { return std::string(i.param.name); });

TEST(SunExtract, TransformMapsToSunIntoTheWorld) {
    const EnvLayout env = layoutOf(Layout::LatLong);
    const glm::dvec3 dir = glm::normalize(glm::dvec3(0.6, 0.5, 0.3));
    const test::SunSky sky = test::makeSunSky(env, dir, 2.0 * kDeg, glm::dvec3(2000.0));
    FrameOptions f;
    f.rotate_y_deg = 90.0;
    const glm::dmat3 t = frameTransform(f);
    Result<SunExtraction> x = extractSun(env, sky.map.data(), t);
    ASSERT_TRUE(x && x->sun);
    EXPECT_LT(angleDeg(x->sun->to_sun, t * dir), 0.05);
}

// docs/sun.md#tests: maps without a sun give no sun, with the reason, and the residual is the map.
TEST(SunExtract, MapsWithoutSunGiveNone) {
    const EnvLayout env{Layout::LatLong, LatLongConvention::Gltf, 256, 128};
    std::vector<float> furnace(size_t(3) * 256 * 128, 1.0f);
    Result<SunExtraction> x = extractSun(env, furnace.data(), glm::dmat3(1.0));
    ASSERT_TRUE(x);
    EXPECT_FALSE(x->sun);
    EXPECT_NE(x->reason.find("mean luminance"), std::string::npos) << x->reason;
    EXPECT_EQ(x->residual, furnace);

    // Overcast: a bright but broad glow (8 degrees).
    test::SunSky glow = test::makeSunSky(env, glm::normalize(glm::dvec3(0.3, 0.8, 0.2)), 8.0 * kDeg, glm::dvec3(400.0));
    x = extractSun(env, glow.map.data(), glm::dmat3(1.0));
    ASSERT_TRUE(x);
    EXPECT_FALSE(x->sun);
    EXPECT_NE(x->reason.find("not compact"), std::string::npos) << x->reason;
    EXPECT_EQ(x->residual, glow.map);

    // A compact light that carries too little of the flux.
    test::SunSky faint =
        test::makeSunSky(env, glm::normalize(glm::dvec3(0.3, 0.8, 0.2)), 2.0 * kDeg, glm::dvec3(150.0));
    x = extractSun(env, faint.map.data(), glm::dmat3(1.0));
    ASSERT_TRUE(x);
    EXPECT_FALSE(x->sun);
    EXPECT_NE(x->reason.find("luminous flux"), std::string::npos) << x->reason;
}

TEST(SunExtract, NonFiniteTexelsAreLeftAlone) {
    const EnvLayout env = layoutOf(Layout::LatLong);
    test::SunSky sky = test::makeSunSky(env, glm::dvec3(0.0, 0.0, 1.0), 2.0 * kDeg, glm::dvec3(2000.0));
    sky.map[0] = std::nanf("");
    Result<SunExtraction> x = extractSun(env, sky.map.data(), glm::dmat3(1.0));
    ASSERT_TRUE(x && x->sun);
    EXPECT_TRUE(std::isnan(x->residual[0]));
}

TEST(SunExtract, RefusesBadOptions) {
    const EnvLayout env{Layout::LatLong, LatLongConvention::Gltf, 8, 4};
    std::vector<float> m(8 * 4 * 3, 1.0f);
    SunOptions o;
    o.threshold = 0.0;
    EXPECT_EQ(extractSun(env, m.data(), glm::dmat3(1.0), o).error().code, ErrorCode::InvalidArgument);
    o = {};
    o.max_radius_deg = 50.0;
    EXPECT_EQ(extractSun(env, m.data(), glm::dmat3(1.0), o).error().code, ErrorCode::InvalidArgument);
    o = {};
    o.min_share = 1.5;
    EXPECT_EQ(extractSun(env, m.data(), glm::dmat3(1.0), o).error().code, ErrorCode::InvalidArgument);
    const EnvLayout bad{Layout::LatLong, LatLongConvention::Gltf, 8, 8};
    EXPECT_EQ(extractSun(bad, m.data(), glm::dmat3(1.0)).error().code, ErrorCode::InvalidArgument);
}

// The oracle: for each theta of the cap, the azimuthal integral of max(0, a + b cos phi) in closed
// form, then composite Simpson over theta in [0, alpha].
double capOracle(double alpha, double beta) {
    const int n = 20000;
    auto ring = [&](double th) {
        const double a = std::cos(beta) * std::cos(th), b = std::sin(beta) * std::sin(th);
        double v;
        if (a >= std::abs(b))
            v = 2.0 * kPi * a;
        else if (a <= -std::abs(b))
            v = 0.0;
        else
            v = 2.0 * (a * std::acos(-a / b) + std::sqrt(b * b - a * a));
        return v * std::sin(th);
    };
    const double h = alpha / n;
    double s = ring(0.0) + ring(alpha);
    for (int k = 1; k < n; ++k) s += (k % 2 ? 4.0 : 2.0) * ring(k * h);
    return s * h / 3.0;
}

// docs/sun.md#irradiance-of-the-disc: exact on both sides of and across the terminator.
TEST(SunCap, ClosedFormMatchesNumericalIntegration) {
    for (double alpha_deg : {0.27, 2.0, 5.0, 20.0, 60.0})
        for (double beta_deg = 0.0; beta_deg <= 180.0; beta_deg += 1.0) {
            const double alpha = alpha_deg * kDeg, beta = beta_deg * kDeg;
            const double norm = kPi * std::sin(alpha) * std::sin(alpha);
            EXPECT_NEAR(capCosineIntegral(alpha, beta) / norm, capOracle(alpha, beta) / norm, 1e-8)
                << "alpha " << alpha_deg << " beta " << beta_deg;
        }
    // Dense near the terminator of a small cap, where a point light is wrong.
    const double alpha = 0.5 * kDeg;
    for (double beta_deg = 89.4; beta_deg <= 90.6; beta_deg += 0.02) {
        const double beta = beta_deg * kDeg, norm = kPi * std::sin(alpha) * std::sin(alpha);
        EXPECT_NEAR(capCosineIntegral(alpha, beta) / norm, capOracle(alpha, beta) / norm, 1e-8) << beta_deg;
    }
    EXPECT_GT(capCosineIntegral(alpha, 90.3 * kDeg), 0.0);
}

TEST(SunCap, SunIrradianceIsTheDisc) {
    Sun s;
    s.to_sun = glm::dvec3(0.0, 1.0, 0.0);
    s.angular_radius = 3.0 * kDeg;
    s.solid_angle = 2.0 * kPi * (1.0 - std::cos(s.angular_radius));
    s.illuminance = glm::dvec3(10.0, 20.0, 30.0);
    const glm::dvec3 e = sunIrradiance(s, glm::dvec3(0.0, 1.0, 0.0));
    // Facing the sun: L pi sin^2(alpha), L = illuminance / solid angle.
    const double f = kPi * std::sin(s.angular_radius) * std::sin(s.angular_radius) / s.solid_angle;
    EXPECT_NEAR(e.y, 20.0 * f, 1e-12);
    EXPECT_EQ(sunIrradiance(s, glm::dvec3(0.0, -1.0, 0.0)), glm::dvec3(0.0));
}

}  // namespace
}  // namespace probe
