// SPDX-License-Identifier: Apache-2.0
// Comparison of outputs (diff.h): SH differences against closed forms and a dense-direction
// oracle, solid-angle-weighted map errors, resampling, shadow-map sets, the sidecar parser and
// the tolerance verdicts.
#include <probe/diff.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include <probe/sh.h>

#include "test_rng.h"

namespace probe {
namespace {

constexpr double kPi = std::numbers::pi;

ShDocument furnace(int order) {
    ShDocument s;
    s.radiance = ShCoeffs::zero(order);
    s.radiance->rgb[0] = glm::dvec3(2.0 * std::sqrt(kPi));  // radiance 1: E = pi everywhere
    return s;
}

// ~n points spread evenly over the sphere (Fibonacci lattice): the oracle's dense direction set.
std::vector<glm::dvec3> fibonacci(int n) {
    std::vector<glm::dvec3> v;
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
        v.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
    }
    return v;
}

TEST(DiffSh, IdenticalIsExactlyZero) {
    ShDocument a = furnace(2);
    a.radiance->rgb[3] = glm::dvec3(0.3, -0.2, 0.1);
    const Result<ShDiff> d = diffSh(a, a);
    ASSERT_TRUE(d.ok());
    EXPECT_TRUE(d->mismatches.empty());
    for (const ShSphereDiff& c : d->channels) {
        EXPECT_EQ(c.max_abs, 0.0);
        EXPECT_EQ(c.rms_abs, 0.0);
        EXPECT_EQ(c.max_rel, 0.0);
        EXPECT_EQ(c.rms_rel, 0.0);
    }
    for (const ShBandDiff& b : d->bands) {
        EXPECT_EQ(b.max_abs_radiance, glm::dvec3(0.0));
        EXPECT_EQ(b.rms_rel, 0.0);
    }
    EXPECT_EQ(shExcess(*d, DiffTolerances{0.0, 0.0, 1.0}), "");
}

// dL00 = delta: dE = A0 delta Y00 = (sqrt(pi)/2) delta everywhere; max E of the furnace is pi.
TEST(DiffSh, BandZeroIsAConstantOffset) {
    const ShDocument b = furnace(2);
    ShDocument a = b;
    const double delta = 0.01;
    a.radiance->rgb[0].y += delta;
    const ShDiff d = *diffSh(a, b);
    const double de = std::sqrt(kPi) / 2.0 * delta;
    EXPECT_NEAR(d.channels[1].max_abs, de, 1e-15);
    EXPECT_NEAR(d.channels[1].rms_abs, de, 1e-15);
    EXPECT_NEAR(d.channels[1].max_e, kPi, 1e-13);
    EXPECT_NEAR(d.channels[1].max_rel, de / kPi, 1e-15);
    EXPECT_EQ(d.channels[0].max_abs, 0.0);
    EXPECT_NEAR(d.channels[3].max_abs, 0.7152 * de, 1e-15);
    EXPECT_NEAR(d.bands[0].max_abs_radiance.y, delta, 1e-15);
    EXPECT_EQ(d.bands[1].rms_rel, 0.0);
}

// dL10 = delta (red): dE = A1 delta sqrt(3/4pi) z, extreme at +-Z; rms = A1 delta / sqrt(4 pi).
TEST(DiffSh, BandOneIsALobeAlongZ) {
    const ShDocument b = furnace(2);
    ShDocument a = b;
    const double delta = 0.2;
    a.radiance->rgb[shIndex(1, 0)].x = delta;
    const ShDiff d = *diffSh(a, b);
    const double a1 = 2.0 * kPi / 3.0;
    EXPECT_NEAR(d.channels[0].max_abs, a1 * delta * std::sqrt(3.0 / (4.0 * kPi)), 1e-14);
    EXPECT_NEAR(d.channels[0].rms_abs, a1 * delta / std::sqrt(4.0 * kPi), 1e-15);
    EXPECT_NEAR(std::abs(d.channels[0].worst_dir.z), 1.0, 1e-12);
    EXPECT_EQ(d.max_method, "exact");
}

// Order 4 goes through the icosphere and the local search: dL40 = delta gives
// dE = A4 delta Y40, |dE| largest at the poles, |A4| delta sqrt(9/4pi) with A4 = -pi/24.
TEST(DiffSh, OrderFourPeakAtThePoles) {
    const ShDocument b = furnace(4);
    ShDocument a = b;
    const double delta = 0.5;
    a.radiance->rgb[shIndex(4, 0)] = glm::dvec3(delta);
    const ShDiff d = *diffSh(a, b);
    EXPECT_EQ(d.max_method, "icosphere+refine");
    const double expect = kPi / 24.0 * delta * 3.0 / std::sqrt(4.0 * kPi);
    EXPECT_NEAR(d.channels[2].max_abs, expect, 1e-12 * expect);
    EXPECT_NEAR(std::abs(d.channels[2].worst_dir.z), 1.0, 1e-8);
    EXPECT_NEAR(d.channels[2].max_e, kPi, 1e-12);
    EXPECT_NEAR(d.bands[4].rms_rel, kPi / 24.0 * delta / std::sqrt(4.0 * kPi) / kPi, 1e-15);
}

// Random coefficients: the reported maximum is attained at the reported direction, no direction
// of a dense set exceeds it, and the dense set comes within its own spacing error of it.
void checkAgainstDenseOracle(int order, uint64_t seed) {
    test::SplitMix64 rng{seed};
    ShDocument a = furnace(order), b = furnace(order);
    for (size_t i = 1; i < a.radiance->rgb.size(); ++i) {
        a.radiance->rgb[i] = glm::dvec3(rng.uniform(), rng.uniform(), rng.uniform());
        b.radiance->rgb[i] = glm::dvec3(rng.uniform(), rng.uniform(), rng.uniform());
    }
    const ShDiff d = *diffSh(a, b);
    const ShSphereDiff& r = d.channels[0];
    auto dE = [&](const glm::dvec3& n) { return shIrradiance(*a.radiance, n).x - shIrradiance(*b.radiance, n).x; };
    EXPECT_NEAR(std::abs(dE(r.worst_dir)), r.max_abs, 1e-12 * r.max_abs);
    double dense = 0.0;
    for (const glm::dvec3& n : fibonacci(200000)) dense = std::max(dense, std::abs(dE(n)));
    EXPECT_LE(dense, r.max_abs * (1.0 + 1e-12));
    // 0.45 degree spacing: the nearest point lies within 0.32 degree of the peak, where a function
    // of bands <= 6 has dropped by less than 1e-3 of its peak
    EXPECT_GE(dense, r.max_abs * (1.0 - 1e-3));
}

TEST(DiffSh, MaximumAgreesWithDenseDirectionsOrder2) { checkAgainstDenseOracle(2, 7); }
TEST(DiffSh, MaximumAgreesWithDenseDirectionsOrder3) { checkAgainstDenseOracle(3, 11); }
TEST(DiffSh, MaximumAgreesWithDenseDirectionsOrder6) { checkAgainstDenseOracle(6, 13); }

TEST(DiffSh, ConventionMismatchesAreReportedNotMeasured) {
    ShDocument a = furnace(2), b = furnace(2);
    a.convention.window = Window::Hann;
    a.convention.cutoff = 3.0;
    b.convention.working_space = "ACEScg";
    const ShDiff d = *diffSh(a, b);
    ASSERT_EQ(d.mismatches.size(), 3u);
    EXPECT_EQ(d.mismatches[0].field, "convention.window");
    EXPECT_EQ(d.mismatches[0].a, "hann");
    EXPECT_EQ(d.mismatches[1].field, "convention.workingSpace");
    EXPECT_EQ(d.mismatches[2].field, "convention.cutoff");
    EXPECT_NE(shExcess(d, DiffTolerances{}), "");
    const ShDiff o = *diffSh(furnace(2), furnace(3));
    ASSERT_EQ(o.mismatches.size(), 1u);
    EXPECT_EQ(o.mismatches[0].field, "convention.order");
}

TEST(DiffSh, TransformIsNotAMismatch) {
    ShDocument a = furnace(2);
    a.convention.transform = glm::dmat3(glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0), glm::dvec3(1, 0, 0));
    const ShDiff d = *diffSh(a, furnace(2));
    EXPECT_TRUE(d.mismatches.empty());
    EXPECT_TRUE(d.transform_differs);
}

TEST(DiffSh, ToleranceVerdict) {
    const ShDocument b = furnace(2);
    ShDocument a = b;
    a.radiance->rgb[0].x += 0.01;
    const ShDiff d = *diffSh(a, b);
    const double rel = d.channels[0].max_rel;
    EXPECT_EQ(shExcess(d, DiffTolerances{rel, 0.0, 1.0}), "");
    EXPECT_NE(shExcess(d, DiffTolerances{rel * 0.999, 0.0, 1.0}).find("R max"), std::string::npos);
}

TEST(QuadricMinimum, DirectionAttainsTheValue) {
    test::SplitMix64 rng{3};
    for (int k = 0; k < 50; ++k) {
        glm::dmat4 m(0.0);
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r <= c; ++r) m[c][r] = m[r][c] = rng.uniform();
        const SphereExtremum e = quadricMinimumOnSphere(m);
        const glm::dvec4 n(e.dir, 1.0);
        EXPECT_NEAR(glm::dot(n, m * n), e.value, 1e-12);
        EXPECT_NEAR(glm::length(e.dir), 1.0, 1e-14);
        EXPECT_DOUBLE_EQ(e.value, quadricMinOnSphere(m));
    }
}

// ---------------------------------------------------------------------------------------------

EnvLayout latlong(int w, int h) { return EnvLayout{Layout::LatLong, LatLongConvention::Gltf, w, h}; }

std::vector<float> smoothMap(const EnvLayout& l) {
    std::vector<float> rgb;
    const TexelGeometryTable g(l);
    for (int im = 0; im < imageCount(l); ++im)
        for (int y = 0; y < l.height; ++y)
            for (int x = 0; x < l.width; ++x) {
                const glm::dvec3 d = g(im, x, y).dir;
                rgb.insert(rgb.end(), {float(2.0 + d.x), float(1.5 + d.y), float(1.0 + 0.5 * d.z)});
            }
    return rgb;
}

TEST(DiffEnvironment, IdenticalIsExactlyZero) {
    const EnvLayout l = latlong(64, 32);
    const std::vector<float> a = smoothMap(l);
    const EnvDiff d = *diffEnvironment(l, a.data(), a.data());
    EXPECT_EQ(d.texels, 64 * 32);
    for (const EnvChannelDiff& c : d.channels) {
        EXPECT_EQ(c.mean_rel, 0.0);
        EXPECT_EQ(c.rms_rel, 0.0);
        EXPECT_EQ(c.max_rel, 0.0);
        EXPECT_EQ(c.percentile_rel, 0.0);
        EXPECT_EQ(c.max_abs, 0.0);
    }
}

// A scaled by 1.01: every relative error is 1 % (to the float32 rounding of the scaled value).
TEST(DiffEnvironment, ScaledByOnePercent) {
    const EnvLayout l{Layout::HCross, LatLongConvention::Gltf, 64, 48};
    const std::vector<float> b = smoothMap(l);
    std::vector<float> a = b;
    for (float& v : a) v = float(1.01 * v);
    const EnvDiff d = *diffEnvironment(l, a.data(), b.data());
    EXPECT_EQ(d.texels, 6 * 16 * 16);
    for (const EnvChannelDiff& c : d.channels) {
        EXPECT_NEAR(c.mean_rel, 0.01, 1.2e-7);
        EXPECT_NEAR(c.rms_rel, 0.01, 1.2e-7);
        EXPECT_NEAR(c.max_rel, 0.01, 1.2e-7);
        EXPECT_NEAR(c.percentile_rel, 0.01, 1.2e-7);
    }
}

// One texel doubled: max 1 at that texel's direction, mean = its solid angle / 4 pi, and the
// 99th percentile 0 (the texel weighs far less than 1 % of the sphere).
TEST(DiffEnvironment, OneTexelWithItsDirectionAndWeight) {
    const EnvLayout l = latlong(64, 32);
    const std::vector<float> b = smoothMap(l);
    std::vector<float> a = b;
    const int x = 40, y = 9;
    for (int c = 0; c < 3; ++c) a[3 * (size_t(y) * 64 + x) + c] *= 2.0f;
    const EnvDiff d = *diffEnvironment(l, a.data(), b.data());
    const TexelGeometry t = texelGeometry(l, 0, x, y);
    for (const EnvChannelDiff& c : d.channels) {
        EXPECT_NEAR(c.max_rel, 1.0, 1e-15);
        EXPECT_EQ(c.worst_x, x);
        EXPECT_EQ(c.worst_y, y);
        EXPECT_EQ(c.worst_dir, t.dir);
        EXPECT_NEAR(c.mean_rel, t.solid_angle / (4.0 * kPi), 1e-12);
        EXPECT_NEAR(c.rms_rel, std::sqrt(t.solid_angle / (4.0 * kPi)), 1e-12);
        EXPECT_EQ(c.percentile_rel, 0.0);
    }
    EnvDiffOptions all;
    all.percentile = 1.0;
    EXPECT_NEAR(diffEnvironment(l, a.data(), b.data(), all)->channels[3].percentile_rel, 1.0, 1e-15);
}

TEST(DiffEnvironment, NonFiniteTexelIsInfinitelyWrong) {
    const EnvLayout l = latlong(16, 8);
    const std::vector<float> b = smoothMap(l);
    std::vector<float> a = b;
    a[0] = INFINITY;
    const EnvDiff d = *diffEnvironment(l, a.data(), b.data());
    EXPECT_TRUE(std::isinf(d.channels[0].max_rel));
    EXPECT_EQ(d.channels[1].max_rel, 0.0);
    EXPECT_NE(envExcess(d, DiffTolerances{}), "");
}

// A constant map stays exactly constant through resampling (weights renormalised at face
// edges and empty cross cells), and a map resampled onto its own layout is itself.
TEST(Resample, ConstantAcrossFacesAndIdentityOnItsOwnLayout) {
    const EnvLayout cross{Layout::VCross, LatLongConvention::Gltf, 48, 64};
    const std::vector<float> ones(size_t(48) * 64 * 3, 1.0f);
    const std::vector<float> r = *resampleEnvironment(cross, ones.data(), latlong(64, 32));
    for (float v : r) ASSERT_FLOAT_EQ(v, 1.0f);
    const EnvLayout l = latlong(64, 32);
    const std::vector<float> m = smoothMap(l);
    const std::vector<float> same = *resampleEnvironment(l, m.data(), l);
    for (size_t k = 0; k < m.size(); ++k) ASSERT_NEAR(same[k], m[k], 1e-5f);
}

// A smooth map resampled from a cube onto lat-long: the error of bilinear interpolation of a
// linear function of the direction over texels of angular size h is O(h^2).
TEST(Resample, SmoothMapFromCubeToLatLong) {
    const EnvLayout cube{Layout::HCross, LatLongConvention::Gltf, 128, 96};
    const EnvLayout ll = latlong(128, 64);
    const std::vector<float> src = smoothMap(cube);
    const std::vector<float> r = *resampleEnvironment(cube, src.data(), ll);
    const std::vector<float> ref = smoothMap(ll);
    const EnvDiff d = *diffEnvironment(ll, r.data(), ref.data());
    const double h = kPi / 2.0 / 32.0;  // face texel size at the centre
    EXPECT_LT(d.channels[3].max_rel, h * h);
}

// ---------------------------------------------------------------------------------------------

ShadowSidecar oneMapSet(int w, int h) {
    ShadowSidecarMap m;
    m.file = "s_sun.exr";
    m.width = w;
    m.height = h;
    m.shadow_matrix = glm::dmat4(0.5);
    m.far_plane = 10.0;
    m.bias_constant = 8.0 / 16777216.0 * 10.0;
    m.z.assign(size_t(w) * h, 3.0f);
    for (int x = 0; x < w; ++x) m.z[size_t(x)] = INFINITY;  // row 0 empty
    ShadowSidecarLight l;
    l.name = "sun";
    l.type = LightKind::Directional;
    l.node = 2;
    l.maps.push_back(m);
    ShadowSidecar s;
    s.lights.push_back(l);
    return s;
}

TEST(DiffShadows, IdenticalAgreesEverywhere) {
    const ShadowSidecar s = oneMapSet(16, 8);
    const ShadowDiff d = *diffShadows(s, s);
    ASSERT_EQ(d.maps.size(), 1u);
    EXPECT_EQ(d.maps[0].key, "sun/n2");
    EXPECT_EQ(d.maps[0].agree, 128);
    EXPECT_EQ(d.maps[0].agree_share, 1.0);
    EXPECT_EQ(d.maps[0].max_depth_diff, 0.0);
    EXPECT_EQ(d.maps[0].matrix_max_diff, 0.0);
    EXPECT_EQ(shadowExcess(d, DiffTolerances{0.0, 0.0, 1.0}), "");
}

// A 3x2 block moved 0.5 m further, 4 texels of row 0 covered in A only, 1 texel uncovered in A,
// and one matrix element off by 1e-3.
TEST(DiffShadows, KnownBlockCoverageAndMatrixElement) {
    const ShadowSidecar b = oneMapSet(16, 8);
    ShadowSidecar a = b;
    ShadowSidecarMap& m = a.lights[0].maps[0];
    for (int y = 3; y < 5; ++y)
        for (int x = 5; x < 8; ++x) m.z[size_t(y) * 16 + x] += 0.5f;
    for (int x = 0; x < 4; ++x) m.z[size_t(x)] = 2.0f;
    m.z[size_t(7) * 16 + 15] = INFINITY;
    (*m.shadow_matrix)[3][0] += 1e-3;
    const ShadowDiff d = *diffShadows(a, b);
    const ShadowMapDiff& r = d.maps[0];
    EXPECT_EQ(r.depth_mismatch, 6);
    EXPECT_EQ(r.covered_a_only, 4);
    EXPECT_EQ(r.covered_b_only, 1);
    EXPECT_EQ(r.agree, 128 - 11);
    EXPECT_DOUBLE_EQ(r.agree_share, 117.0 / 128.0);
    EXPECT_DOUBLE_EQ(r.max_depth_diff, 0.5);
    EXPECT_EQ(r.worst_x, 5);
    EXPECT_EQ(r.worst_y, 3);
    EXPECT_NEAR(r.matrix_max_diff, 1e-3, 1e-15);
    EXPECT_NEAR(r.matrix_max_rel, 2e-3, 1e-15);  // relative to 0.5, the largest element
    EXPECT_EQ(r.matrix_worst, "shadowMatrix[3][0]");
    EXPECT_NE(shadowExcess(d, DiffTolerances{}).find("11 of 128"), std::string::npos);
    // a tolerance of 0.5 m makes the block agree
    ShadowDiffOptions o;
    o.tol_depth = 0.5;
    EXPECT_EQ(diffShadows(a, b, o)->maps[0].depth_mismatch, 0);
}

TEST(DiffShadows, SetsAndSizes) {
    const ShadowSidecar b = oneMapSet(16, 8);
    ShadowSidecar a = b;
    a.lights[0].name = "key";
    ShadowDiff d = *diffShadows(a, b);
    EXPECT_EQ(d.only_in_a, std::vector<std::string>{"key/n2"});
    EXPECT_EQ(d.only_in_b, std::vector<std::string>{"sun/n2"});
    EXPECT_NE(shadowExcess(d, DiffTolerances{}), "");
    ShadowSidecar c = oneMapSet(8, 8);
    d = *diffShadows(c, b);
    ASSERT_EQ(d.mismatches.size(), 1u);
    EXPECT_EQ(d.mismatches[0].field, "sun/n2: size");
    c.lights[0].maps[0].z.resize(3);
    EXPECT_EQ(diffShadows(c, b).error().code, ErrorCode::InvalidArgument);
}

TEST(ShadowSidecar, ParsesTheFieldsAndRejectsBadOnes) {
    const std::string ok = R"({"generator": "shadowbake 0.1.0", "scene": "s.gltf", "lights": [{"name": "sun",
        "type": "directional", "node": 2, "maps": [{"file": "x_sun_n2.exr", "width": 4, "height": 2,
        "view": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,-5,1], "projection": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1],
        "shadowMatrix": [0.5,0,0,0, 0,0.5,0,0, 0,0,1,0, 0.5,0.5,0,1], "near": 0.1, "far": 9,
        "depth": "view-z", "texelWorldSize": 0.25, "bias": {"constant": 1e-6, "slope": 1, "normal": 0.5}}]}]})";
    const Result<ShadowSidecar> s = ShadowSidecar::parse(ok);
    ASSERT_TRUE(s.ok()) << s.error().message;
    ASSERT_EQ(s->lights.size(), 1u);
    const ShadowSidecarMap& m = s->lights[0].maps[0];
    EXPECT_EQ(*s->lights[0].node, 2);
    EXPECT_EQ(m.view[3][2], -5.0);
    EXPECT_EQ((*m.shadow_matrix)[3][0], 0.5);
    EXPECT_EQ(m.view_projection, m.projection * m.view);  // computed when absent
    EXPECT_EQ(m.far_plane, 9.0);
    for (const char* bad :
         {"{", R"({"lights": 3})", R"({"lights": [{"type": "area", "maps": []}]})", R"({"lights": [{"type": "spot"}]})",
          R"({"lights": [{"type": "spot", "maps": [{"file": "a"}]}]})"})
        EXPECT_EQ(ShadowSidecar::parse(bad).error().code, ErrorCode::InputInvalid) << bad;
}

}  // namespace
}  // namespace probe
