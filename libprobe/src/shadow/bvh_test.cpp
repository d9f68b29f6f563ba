// SPDX-License-Identifier: Apache-2.0
// The BVH against brute force, and the shadow maps against the BVH ray-cast oracle on the
// third-party glTF samples (skipped when /work/shared/data is absent).
#include <probe/bvh.h>
#include <probe/gltf_scene.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include <probe/shadow_bake.h>

namespace probe {
namespace {

// shadow-map depth equals the ray-cast depth through the same texel centre
// within 1e-5 relative; float32 storage alone is 6e-8.
constexpr double kOracleRel = 1e-5;
// Texels allowed to differ (each must be within one texel of a change of the front surface).
constexpr double kOracleMismatchFraction = 1e-3;
// Shadow-test agreement with the recommended bias at 2048².
constexpr double kShadowAgreement = 0.99;

const double kInf = std::numeric_limits<double>::infinity();

std::string sharedGltf(const std::string& rel) { return std::string(PROBE_SHARED_DATA_DIR) + "/gltf/" + rel; }

TEST(Bvh, ClosestHitEqualsBruteForce) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    Scene s;
    s.materials.push_back({});
    for (int k = 0; k < 2000; ++k) {
        glm::dvec3 c(U(rng), U(rng), U(rng));
        s.triangles.push_back(
            {{c, c + 0.1 * glm::dvec3(U(rng), U(rng), U(rng)), c + 0.1 * glm::dvec3(U(rng), U(rng), U(rng))}, 0, -1});
    }
    Bvh bvh = buildBvh(s);
    int hits = 0;
    for (int r = 0; r < 1000; ++r) {
        glm::dvec3 o(2 * U(rng), 2 * U(rng), 2 * U(rng)), d = glm::normalize(glm::dvec3(U(rng), U(rng), U(rng)));
        // brute force: the plane/inside-outside test written independently of bvh.cpp
        double best = kInf;
        for (const auto& t : s.triangles) {
            glm::dvec3 n = glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
            double den = glm::dot(n, d);
            if (den == 0) continue;
            double tt = glm::dot(n, t.p[0] - o) / den;
            if (tt <= 0) continue;
            glm::dvec3 p = o + tt * d;
            bool in = glm::dot(glm::cross(t.p[1] - t.p[0], p - t.p[0]), n) >= 0 &&
                      glm::dot(glm::cross(t.p[2] - t.p[1], p - t.p[1]), n) >= 0 &&
                      glm::dot(glm::cross(t.p[0] - t.p[2], p - t.p[2]), n) >= 0;
            if (in) best = std::min(best, tt);
        }
        auto h = intersectRay(bvh, s, o, d, 0.0, kInf);
        ASSERT_EQ(h.has_value(), std::isfinite(best)) << r;
        if (h) {
            EXPECT_NEAR(h->t, best, 1e-9 * std::max(1.0, best));
            ++hits;
            EXPECT_TRUE(occluded(bvh, s, o, d, 0.0, h->t * 1.001));
            EXPECT_FALSE(occluded(bvh, s, o, d, 0.0, h->t * 0.999));
        }
    }
    EXPECT_GT(hits, 50);
}

struct OracleStats {
    long long texels = 0, mismatches = 0, unexplained = 0, hits = 0;
};

// Compares one map with the ray cast through every texel centre.
OracleStats compareWithOracle(const Scene& scene, const Bvh& bvh, const MapPlan& m, const std::vector<float>& z) {
    const int W = m.raster.width, H = m.raster.height;
    std::vector<double> ref(std::size_t(W) * H, kInf);
    std::vector<std::int64_t> tri(std::size_t(W) * H, -1);
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            glm::dvec3 o, d;
            texelRay(m.raster, i, j, o, d);
            auto h = intersectRay(bvh, scene, o, d, 0.0, kInf, m.raster.cull);
            if (!h) continue;
            std::size_t k = std::size_t(j) * W + i;
            tri[k] = h->triangle;
            ref[k] = m.radial ? h->t : -(m.raster.view * glm::dvec4(o + h->t * d, 1.0)).z;
        }
    OracleStats st;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            std::size_t k = std::size_t(j) * W + i;
            ++st.texels;
            st.hits += tri[k] >= 0;
            double got = z[k];
            bool ok = std::isfinite(ref[k]) ? std::abs(got - ref[k]) <= kOracleRel * std::abs(ref[k]) : std::isinf(got);
            if (ok) continue;
            ++st.mismatches;
            bool edge = false;
            for (int dj = -1; dj <= 1; ++dj)
                for (int di = -1; di <= 1; ++di) {
                    int ii = i + di, jj = j + dj;
                    if (ii < 0 || jj < 0 || ii >= W || jj >= H) continue;
                    edge = edge || tri[std::size_t(jj) * W + ii] != tri[k];
                }
            st.unexplained += !edge;
        }
    return st;
}

struct SampleCase {
    const char* file;
    bool scene_lights;  // bake the scene's own KHR_lights_punctual lights
    CullMode cull = CullMode::None;
};

const SampleCase kSamples[] = {
    {"Box/glTF/Box.gltf", false},
    {"Box/glTF-Binary/Box.glb", false},
    {"Box/glTF-Embedded/Box.gltf", false},
    {"BoxInterleaved/glTF/BoxInterleaved.gltf", false},
    {"BoxInterleaved/glTF-Binary/BoxInterleaved.glb", false},
    {"SimpleSparseAccessor/glTF/SimpleSparseAccessor.gltf", false},
    {"2CylinderEngine/glTF-Binary/2CylinderEngine.glb", false},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_00.gltf", false, CullMode::None},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_01.gltf", false, CullMode::Back},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_02.gltf", false, CullMode::None},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_03.gltf", false, CullMode::Back},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_04.gltf", false, CullMode::None},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_05.gltf", false, CullMode::Back},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_06.gltf", false, CullMode::None},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_07.gltf", false, CullMode::Back},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_08.gltf", false, CullMode::None},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_09.gltf", false, CullMode::Back},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_10.gltf", false, CullMode::None},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_11.gltf", false, CullMode::Back},
    {"AssetGenerator/Node_NegativeScale/Node_NegativeScale_12.gltf", false, CullMode::None},
    {"Fox/glTF-Binary/Fox.glb", false},
    {"AnimatedMorphCube/glTF-Binary/AnimatedMorphCube.glb", false},
    {"BevyLights/DepthOfFieldExample.glb", true},
    {"BevyLights/Cubes.glb", true},
};

TEST(ShadowOracle, SamplesMatchRayCastPerTexel) {
    if (!std::filesystem::exists(sharedGltf("Box/glTF/Box.gltf"))) GTEST_SKIP() << "shared glTF samples absent";
    for (const SampleCase& c : kSamples) {
        auto scene = loadGltfScene(sharedGltf(c.file));
        ASSERT_TRUE(scene.ok()) << c.file << ": " << scene.error().message;
        Bvh bvh = buildBvh(*scene);
        std::vector<SceneLight> lights;
        if (c.scene_lights) {
            lights = scene->lights;
            ASSERT_FALSE(lights.empty()) << c.file;
        } else {
            glm::dvec3 lo = scene->bounds_min, hi = scene->bounds_max, ctr = 0.5 * (lo + hi);
            double r = 0.5 * glm::length(hi - lo);
            lights.push_back(commandLineLight(LightKind::Directional, {}, {0.3, -1.0, 0.2}));
            lights.push_back(commandLineLight(LightKind::Spot, ctr + glm::dvec3(0.4, 2.0, 0.7) * r,
                                              -glm::dvec3(0.4, 2.0, 0.7), 0.5));
            lights.push_back(commandLineLight(LightKind::Point, ctr + glm::dvec3(0.1, 1.3, -0.2) * r, {0, 0, -1}));
        }
        BakeOptions o;
        o.size = 128;     // every texel is compared: 128² keeps the Debug+ASan job near a minute
        o.cull = c.cull;  // odd negative-scale cases with back-face culling (mirrored winding)
        auto plans = planShadowMaps(*scene, lights, o);
        ASSERT_TRUE(plans.ok()) << c.file;
        OracleStats total;
        for (const MapPlan& m : *plans) {
            auto z = rasterizeDepth(*scene, m.raster);
            ASSERT_TRUE(z.ok());
            OracleStats st = compareWithOracle(*scene, bvh, m, *z);
            total.texels += st.texels;
            total.mismatches += st.mismatches;
            total.unexplained += st.unexplained;
            total.hits += st.hits;
        }
        EXPECT_EQ(total.unexplained, 0) << c.file;
        EXPECT_LE(double(total.mismatches), kOracleMismatchFraction * double(total.texels)) << c.file;
        EXPECT_GT(total.hits, total.texels / 50) << c.file;
        RecordProperty(std::string("mismatch_") + c.file,
                       std::to_string(total.mismatches) + "/" + std::to_string(total.texels));
    }
}

// 10,000 surface points seen from a camera: in shadow by the 2048² map with the recommended
// bias == in shadow by a ray cast toward the light, for at least 99 % of them.
double shadowAgreement(const Scene& scene, const SceneLight& light, int* counted) {
    BakeOptions o;
    o.size = 2048;
    auto plans = planShadowMaps(scene, {light}, o);
    EXPECT_TRUE(plans.ok());
    const MapPlan& m = (*plans)[0];
    auto z = rasterizeDepth(scene, m.raster);
    EXPECT_TRUE(z.ok());
    Bvh bvh = buildBvh(scene);
    const glm::dmat4 S = shadowMatrix(m);
    glm::dvec3 lo = scene.bounds_min, hi = scene.bounds_max, ctr = 0.5 * (lo + hi);
    double r = 0.5 * glm::length(hi - lo);
    glm::dvec3 eye = ctr + glm::normalize(glm::dvec3(1.0, 0.8, 1.2)) * (2.2 * r);
    glm::dvec3 f = glm::normalize(ctr - eye), x = glm::normalize(glm::cross(f, glm::dvec3(0, 1, 0))),
               y = glm::cross(x, f);
    const glm::dvec3 to_light = glm::normalize(glm::dvec3(light.world[2]));  // the light looks down its −Z
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> U(-0.45, 0.45);
    int agree = 0, n = 0;
    for (int tries = 0; n < 10000 && tries < 200000; ++tries) {
        glm::dvec3 d = glm::normalize(f + U(rng) * x + U(rng) * y);
        auto h = intersectRay(bvh, scene, eye, d, 0.0, kInf);
        if (!h) continue;
        const SceneTriangle& t = scene.triangles[h->triangle];
        glm::dvec3 p = eye + h->t * d;
        glm::dvec3 nrm = glm::normalize(glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]));
        if (glm::dot(nrm, d) > 0) nrm = -nrm;
        double cos_t = glm::dot(nrm, to_light);
        if (cos_t <= 0.0) continue;  // facing away from the light: unlit by N·L either way
        ++n;
        bool ray = occluded(bvh, scene, p + nrm * (1e-7 * r), to_light, 0.0, kInf);
        const double s = m.texel_world_size;
        glm::dvec3 pp = p + nrm * (m.bias_normal * s);
        glm::dvec4 q = S * glm::dvec4(pp, 1.0);
        double u = q.x / q.w, v = q.y / q.w;
        bool map = false;
        if (u >= 0 && u < 1 && v >= 0 && v < 1) {
            int i = int(u * o.size), j = int(v * o.size);
            double tan_t = std::sqrt(std::max(0.0, 1 - cos_t * cos_t)) / cos_t;
            map =
                q.z - (m.bias_constant + m.bias_slope * s * std::min(tan_t, 10.0)) > (*z)[std::size_t(j) * o.size + i];
        }
        agree += map == ray;
    }
    *counted = n;
    return n ? double(agree) / n : 0.0;
}

TEST(ShadowOracle, ShadowTestAgreementAt2048) {
    if (!std::filesystem::exists(sharedGltf("BevyLights/DepthOfFieldExample.glb")))
        GTEST_SKIP() << "shared glTF samples absent";
    {
        auto scene = loadGltfScene(sharedGltf("BevyLights/DepthOfFieldExample.glb"));
        ASSERT_TRUE(scene.ok());
        ASSERT_FALSE(scene->lights.empty());
        int n = 0;
        double a = shadowAgreement(*scene, scene->lights[0], &n);
        EXPECT_EQ(n, 10000);
        EXPECT_GE(a, kShadowAgreement) << "DepthOfFieldExample sun";
        RecordProperty("agreement_dof", std::to_string(a));
    }
    {
        auto scene = loadGltfScene(sharedGltf("2CylinderEngine/glTF-Binary/2CylinderEngine.glb"));
        ASSERT_TRUE(scene.ok());
        int n = 0;
        double a = shadowAgreement(*scene, commandLineLight(LightKind::Directional, {}, {0.3, -1.0, 0.2}), &n);
        EXPECT_EQ(n, 10000);
        EXPECT_GE(a, kShadowAgreement) << "2CylinderEngine";
        RecordProperty("agreement_engine", std::to_string(a));
    }
}

}  // namespace
}  // namespace probe
