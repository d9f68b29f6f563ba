// SPDX-License-Identifier: Apache-2.0
// Analytic tests of the depth rasteriser and the light views: depth of known planes through
// every texel centre (directional, spot, point), the GL cube-face orientation, the top-left
// rule, culling, and a box's shadow footprint on the ground through shadowMatrix and the bias.
#include <probe/shadow_raster.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <probe/gltf_scene.h>
#include <probe/shadow_bake.h>

#include "scene/gltf_test_util.h"

namespace probe {
namespace {

// Stored depths are float32 roundings of double plane values: half an ulp is 6e-8 relative;
// 1e-6 leaves room for the double arithmetic of setup and interpolation.
constexpr double kDepthRel = 1e-6;

std::string scratch(const std::string& name) {
    return std::string(PROBE_BUILD_DIR) + "/test_scratch/shadow_raster/" + name;
}

Scene loadOrDie(const std::string& path) {
    auto s = loadGltfScene(path);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    return s.ok() ? std::move(*s) : Scene{};
}

MapPlan planOne(const Scene& scene, const SceneLight& light, int size, int index = 0, CullMode cull = CullMode::None) {
    BakeOptions o;
    o.size = size;
    o.cull = cull;
    auto plans = planShadowMaps(scene, {light}, o);
    EXPECT_TRUE(plans.ok());
    return (*plans)[std::size_t(index)];
}

// Ray / bounded plane: the plane through c with axes u, v (half extents) ; returns t or inf.
double rayRect(glm::dvec3 o, glm::dvec3 d, glm::dvec3 c, glm::dvec3 u, glm::dvec3 v) {
    glm::dvec3 n = glm::cross(u, v);
    double den = glm::dot(n, d);
    if (den == 0.0) return std::numeric_limits<double>::infinity();
    double t = glm::dot(n, c - o) / den;
    glm::dvec3 p = o + t * d - c;
    double a = glm::dot(p, u) / glm::dot(u, u), b = glm::dot(p, v) / glm::dot(v, v);
    if (t <= 0 || std::abs(a) > 1 || std::abs(b) > 1) return std::numeric_limits<double>::infinity();
    return t;
}

// An n x n orthographic view with NDC = world x, y, looking down -Z, depth between z = -1 and -3.
RasterView orthoUnitView(int n) {
    RasterView rv;
    rv.view = glm::dmat4(1.0);
    rv.projection = glm::dmat4(1.0);
    rv.projection[2][2] = -1.0;
    rv.projection[3][2] = -2.0;
    rv.width = rv.height = n;
    return rv;
}

TEST(ShadowRaster, DirectionalQuadsExactDepth) {
    // ground [−1,1]² at y = 0 and a tilted quad above it; the sun straight down (up = +Z rule)
    test::GltfBuilder b;
    std::vector<glm::vec3> p;
    std::vector<std::uint32_t> idx;
    // float-exact corners: the file stores float32 positions, the analytic planes are double
    const glm::dvec3 c(0.125, 1.0, -0.25), u(0.25, 0.0625, 0.0), v(0.0, 0.0, 0.3125);
    test::appendQuad(p, idx, {0, 0, 0}, {1, 0, 0}, {0, 0, -1});
    test::appendQuad(p, idx, glm::vec3(c), glm::vec3(u), glm::vec3(v));
    b.addNode({{"mesh", b.addTriangles(p, idx)}});
    Scene scene = loadOrDie(b.write(scratch("dirquad"), "scene"));
    SceneLight sun = commandLineLight(LightKind::Directional, {}, {0, -1, 0});
    MapPlan m = planOne(scene, sun, 96);
    auto z = rasterizeDepth(scene, m.raster);
    ASSERT_TRUE(z.ok());
    int high = 0;
    for (int j = 0; j < 96; ++j)
        for (int i = 0; i < 96; ++i) {
            glm::dvec3 o, d;
            texelRay(m.raster, i, j, o, d);
            double t = std::min(rayRect(o, d, c, u, v), rayRect(o, d, {0, 0, 0}, {1, 0, 0}, {0, 0, -1}));
            ASSERT_TRUE(std::isfinite(t)) << "the ground fills the fitted map";
            double expect = -(m.raster.view * glm::dvec4(o + t * d, 1.0)).z;
            double got = (*z)[std::size_t(j) * 96 + i];
            ASSERT_NEAR(got, expect, kDepthRel * expect) << i << "," << j;
            high += std::abs(expect - got) < 1e-3 && (o + t * d).y > 0.5;
        }
    EXPECT_GT(high, 96 * 96 / 40);  // the upper quad is really seen (about 3 % of the map)
    // the light looks straight down, so up = +Z (docs/shadowbake.md); lookAt's right = forward × up = −X
    glm::dvec4 px = m.raster.view * glm::dvec4(1, 0, 0, 0), pz = m.raster.view * glm::dvec4(0, 0, 1, 0);
    EXPECT_NEAR(px.x, -1.0, 1e-12);
    EXPECT_NEAR(pz.y, 1.0, 1e-12);
}

TEST(ShadowRaster, SpotTiltedQuadExactDepthAndCoverage) {
    test::GltfBuilder b;
    std::vector<glm::vec3> p;
    std::vector<std::uint32_t> idx;
    const glm::dvec3 c(0.0, 0.0, -2.0), u(1.0, 0.0, -0.5), v(0.0, 0.8, 0.0);
    test::appendQuad(p, idx, glm::vec3(c), glm::vec3(u), glm::vec3(v));
    b.addNode({{"mesh", b.addTriangles(p, idx)}});
    Scene scene = loadOrDie(b.write(scratch("spotquad"), "scene"));
    SceneLight spot = commandLineLight(LightKind::Spot, {0, 0, 0}, {0, 0, -1}, 30.0 * 3.14159265358979323846 / 180.0);
    MapPlan m = planOne(scene, spot, 128);
    EXPECT_FALSE(m.radial);
    EXPECT_NEAR(m.raster.projection[1][1], 1.0 / std::tan(30.0 * 3.14159265358979323846 / 180.0),
                1e-12);  // fov = 2·outer
    auto z = rasterizeDepth(scene, m.raster);
    ASSERT_TRUE(z.ok());
    int covered = 0, empty = 0;
    for (int j = 0; j < 128; ++j)
        for (int i = 0; i < 128; ++i) {
            glm::dvec3 o, d;
            texelRay(m.raster, i, j, o, d);
            double t = rayRect(o, d, c, u, v);
            double got = (*z)[std::size_t(j) * 128 + i];
            if (!std::isfinite(t)) {
                ASSERT_TRUE(std::isinf(got)) << i << "," << j;
                ++empty;
                continue;
            }
            double expect = -(m.raster.view * glm::dvec4(o + t * d, 1.0)).z;  // view depth
            ASSERT_NEAR(got, expect, kDepthRel * expect) << i << "," << j;
            ++covered;
        }
    EXPECT_GT(covered, 1000);
    EXPECT_GT(empty, 1000);
}

// docs/conventions.md#environment-map-layouts cube-face direction for face f at face coordinates (s, t) ∈ (0,1)², t = 0
// at the top.
glm::dvec3 specFaceDir(int f, double s, double t) {
    double a = 2 * s - 1, b = 2 * t - 1;
    switch (f) {
        case 0:
            return {1, -b, -a};
        case 1:
            return {-1, -b, a};
        case 2:
            return {a, 1, b};
        case 3:
            return {a, -1, -b};
        case 4:
            return {a, -b, 1};
        default:
            return {-a, -b, -1};
    }
}

TEST(ShadowRaster, PointLightAtCubeCentreAllFacesRadialExact) {
    const glm::dvec3 L(0.3, -0.2, 0.5);
    const double h = 1.5;
    test::GltfBuilder b;
    std::vector<glm::vec3> p;
    std::vector<std::uint32_t> idx;
    test::appendBox(p, idx, glm::vec3(L - h), glm::vec3(L + h));
    b.addNode({{"mesh", b.addTriangles(p, idx)}});
    Scene scene = loadOrDie(b.write(scratch("pointcube"), "scene"));
    SceneLight point = commandLineLight(LightKind::Point, L, {0, 0, -1});
    const int N = 48;
    for (int f = 0; f < 6; ++f) {
        MapPlan m = planOne(scene, point, N, f);
        ASSERT_EQ(m.face, f);
        EXPECT_EQ(m.raster.row_zero_ndc_y, -1);
        auto z = rasterizeDepth(scene, m.raster);
        ASSERT_TRUE(z.ok());
        for (int j = 0; j < N; ++j)
            for (int i = 0; i < N; ++i) {
                glm::dvec3 v = specFaceDir(f, (i + 0.5) / N, (j + 0.5) / N);
                double expect = h * glm::length(v);  // v's major component is ±1: the wall at distance h
                ASSERT_NEAR((*z)[std::size_t(j) * N + i], expect, kDepthRel * expect)
                    << "face " << f << " texel " << i << "," << j;
            }
    }
}

TEST(ShadowRaster, CubeFaceOrientationMarker) {
    // walls at distance 2; one small marker per face at distance 1 along the
    // docs/conventions.md#environment-map-layouts direction of face texel (s0, t0): it must appear in that face at that
    // texel only.
    const int N = 64;
    const double s0 = 0.7, t0 = 0.2;
    test::GltfBuilder b;
    std::vector<glm::vec3> p;
    std::vector<std::uint32_t> idx;
    test::appendBox(p, idx, glm::vec3(-2), glm::vec3(2));
    for (int f = 0; f < 6; ++f) {
        glm::dvec3 dir = specFaceDir(f, s0, t0);  // major component ±1: the marker plane at distance 1
        int axis = std::abs(dir.x) == 1 ? 0 : (std::abs(dir.y) == 1 ? 1 : 2);
        glm::dvec3 u(0.0), v(0.0);
        u[(axis + 1) % 3] = 0.06;
        v[(axis + 2) % 3] = 0.06;
        test::appendQuad(p, idx, glm::vec3(dir), glm::vec3(u), glm::vec3(v));
    }
    b.addNode({{"mesh", b.addTriangles(p, idx)}});
    Scene scene = loadOrDie(b.write(scratch("cubemarker"), "scene"));
    SceneLight point = commandLineLight(LightKind::Point, {0, 0, 0}, {0, 0, -1});
    const int i0 = int(s0 * N), j0 = int(t0 * N);
    for (int f = 0; f < 6; ++f) {
        MapPlan m = planOne(scene, point, N, f);
        auto z = rasterizeDepth(scene, m.raster);
        ASSERT_TRUE(z.ok());
        auto at = [&](int i, int j) { return double((*z)[std::size_t(j) * N + i]); };
        double marker = glm::length(specFaceDir(f, (i0 + 0.5) / N, (j0 + 0.5) / N));
        EXPECT_NEAR(at(i0, j0), marker, kDepthRel * marker) << "face " << f;
        EXPECT_NEAR(at(N - 1 - i0, j0), 2 * glm::length(specFaceDir(f, (N - i0 - 0.5) / N, (j0 + 0.5) / N)), 1e-5)
            << "face " << f;
        EXPECT_NEAR(at(i0, N - 1 - j0), 2 * glm::length(specFaceDir(f, (i0 + 0.5) / N, (N - j0 - 0.5) / N)), 1e-5)
            << "face " << f;
    }
}

// Two triangles sharing a diagonal through texel centres, and a fan around a texel centre:
// every centre is covered exactly once (top-left rule, no cracks, no double hits).
TEST(ShadowRaster, TopLeftRuleCoversSharedEdgesOnce) {
    const int N = 8;
    const RasterView rv = orthoUnitView(N);
    auto count = [&](const std::vector<std::array<glm::dvec3, 3>>& tris) {
        std::vector<int> hits(N * N, 0);
        for (const auto& t : tris) {
            Scene s;
            s.materials.push_back({});
            s.triangles.push_back({{t[0], t[1], t[2]}, 0, -1});
            auto z = rasterizeDepth(s, rv);
            EXPECT_TRUE(z.ok());
            for (int k = 0; k < N * N; ++k) hits[std::size_t(k)] += std::isfinite((*z)[std::size_t(k)]);
        }
        return hits;
    };
    // the diagonal x = y goes through the centres i + j = N − 1
    auto h1 = count({{{{-1, -1, -2}, {1, -1, -2}, {1, 1, -2}}}, {{{-1, -1, -2}, {1, 1, -2}, {-1, 1, -2}}}});
    for (int k = 0; k < N * N; ++k) EXPECT_EQ(h1[std::size_t(k)], 1) << k;
    // a fan of 6 triangles around the centre of texel (3, 4), inside the square [−0.75, 0.75]²
    const double cx = 2.0 * 3.5 / N - 1, cy = 1 - 2.0 * 4.5 / N;
    std::vector<std::array<glm::dvec3, 3>> fan;
    glm::dvec3 ring[6] = {{-0.75, -0.75, -2}, {0.75, -0.75, -2}, {0.75, 0, -2},
                          {0.75, 0.75, -2},   {-0.75, 0.75, -2}, {-0.75, 0, -2}};
    for (int k = 0; k < 6; ++k) fan.push_back({glm::dvec3(cx, cy, -2), ring[k], ring[(k + 1) % 6]});
    auto h2 = count(fan);
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
            double x = 2.0 * (i + 0.5) / N - 1, y = 1 - 2.0 * (j + 0.5) / N;
            bool strictly_inside = std::abs(x) < 0.75 && std::abs(y) < 0.75;
            if (strictly_inside) {
                EXPECT_EQ(h2[std::size_t(j * N + i)], 1) << i << "," << j;
            }
        }
}

TEST(ShadowRaster, CullingAndDoubleSided) {
    // one quad facing the light (CCW seen from +Z = toward the light) and one facing away
    RasterView rv = orthoUnitView(4);
    Scene s;
    s.materials.push_back({});
    SceneMaterial ds;
    ds.double_sided = true;
    s.materials.push_back(ds);
    s.triangles.push_back({{{-1, -1, -2}, {1, -1, -2}, {1, 1, -2}}, 0, -1});        // front (CCW in NDC)
    s.triangles.push_back({{{-1, -1, -1.5}, {-1, 1, -1.5}, {1, 1, -1.5}}, 0, -1});  // back, nearer
    auto depthAt = [&](CullMode c, int i, int j) {
        rv.cull = c;
        auto z = rasterizeDepth(s, rv);
        return (*z)[std::size_t(j) * 4 + i];
    };
    // texel (3, 3): x = 0.75, y = −0.75 lies only in the front triangle; (0, 0) only in the back one
    EXPECT_FLOAT_EQ(depthAt(CullMode::None, 3, 3), 2.0f);
    EXPECT_FLOAT_EQ(depthAt(CullMode::None, 0, 0), 1.5f);
    EXPECT_TRUE(std::isinf(depthAt(CullMode::Back, 0, 0)));
    EXPECT_FLOAT_EQ(depthAt(CullMode::Back, 3, 3), 2.0f);
    EXPECT_TRUE(std::isinf(depthAt(CullMode::Front, 3, 3)));
    s.triangles[1].material = 1;  // doubleSided: never culled
    EXPECT_FLOAT_EQ(depthAt(CullMode::Back, 0, 0), 1.5f);
}

// alphaMode MASK: a quad whose texture is transparent on its left half covers only the texels
// whose interpolated u is >= 0.5, in the rasteriser and in the BVH alike.
TEST(ShadowRaster, AlphaMaskTextureCoversPerTexel) {
    const int N = 16;
    const RasterView rv = orthoUnitView(N);
    Scene s;
    s.materials.push_back({});
    SceneMaterial m;
    m.alpha_mode = AlphaMode::Mask;
    m.alpha_cutoff = 0.5;
    m.texture = 0;
    s.materials.push_back(m);
    AlphaTexture tex;
    tex.width = 4;
    tex.height = 1;
    tex.alpha = {0, 0, 1, 1};
    tex.mag_filter = TextureFilter::Nearest;
    tex.wrap_s = tex.wrap_t = WrapMode::ClampToEdge;
    s.textures.push_back(tex);
    // the quad [−1,1]² at z = −2 with u = (x + 1)/2
    s.uvs.push_back({glm::dvec2(0, 1), glm::dvec2(1, 1), glm::dvec2(1, 0)});
    s.uvs.push_back({glm::dvec2(0, 1), glm::dvec2(1, 0), glm::dvec2(0, 0)});
    s.triangles.push_back({{{-1, -1, -2}, {1, -1, -2}, {1, 1, -2}}, 1, 0});
    s.triangles.push_back({{{-1, -1, -2}, {1, 1, -2}, {-1, 1, -2}}, 1, 1});
    auto z = rasterizeDepth(s, rv);
    ASSERT_TRUE(z.ok());
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
            bool opaque = (i + 0.5) / N >= 0.5;  // nearest texel of u: columns 2, 3 are opaque
            EXPECT_EQ(std::isfinite((*z)[std::size_t(j) * N + i]), opaque) << i << "," << j;
        }
}

TEST(ShadowRaster, DeterministicForAnyThreadCount) {
    test::GltfBuilder b;
    std::vector<glm::vec3> p;
    std::vector<std::uint32_t> idx;
    for (int k = 0; k < 300; ++k) {
        float a = 0.37f * k, r = 0.02f * (k % 50);
        test::appendBox(p, idx, glm::vec3(r * std::cos(a), 0.01f * k, r * std::sin(a)),
                        glm::vec3(r * std::cos(a) + 0.1f, 0.01f * k + 0.05f, r * std::sin(a) + 0.07f));
    }
    b.addNode({{"mesh", b.addTriangles(p, idx)}});
    Scene scene = loadOrDie(b.write(scratch("determinism"), "scene"));
    MapPlan m = planOne(scene, commandLineLight(LightKind::Spot, {0.3, 4, 0.2}, {0, -1, 0.1}, 0.6), 256);
    ExecOptions one, two, many;
    one.threads = 1;
    two.threads = 2;
    many.threads = 7;
    auto a = rasterizeDepth(scene, m.raster, one), c = rasterizeDepth(scene, m.raster, two),
         d = rasterizeDepth(scene, m.raster, many);
    ASSERT_TRUE(a.ok() && c.ok() && d.ok());
    EXPECT_EQ(0, std::memcmp(a->data(), c->data(), a->size() * 4));
    EXPECT_EQ(0, std::memcmp(a->data(), d->data(), a->size() * 4));
}

// Möller–Trumbore: t of the ray (o, d) through triangle t, or +inf.
double rayTriangle(glm::dvec3 o, glm::dvec3 d, const SceneTriangle& t) {
    const glm::dvec3 e1 = t.p[1] - t.p[0], e2 = t.p[2] - t.p[0], q = glm::cross(d, e2);
    const double det = glm::dot(e1, q);
    if (det == 0.0) return std::numeric_limits<double>::infinity();
    const glm::dvec3 s = o - t.p[0], r = glm::cross(s, e1);
    const double u = glm::dot(s, q) / det, v = glm::dot(d, r) / det, h = glm::dot(e2, r) / det;
    if (u < 0 || v < 0 || u + v > 1 || h <= 0) return std::numeric_limits<double>::infinity();
    return h;
}

// Thousands of triangles from a tenth of a texel to 5 texels wide (the sizes of dense meshes:
// many cover no texel centre, most a few; the larger ones take the general path), against a ray
// cast through every texel centre: the same texels covered, the same depth.
TEST(ShadowRaster, SmallTrianglesMatchRayCast) {
    const int N = 48;
    RasterView ortho = orthoUnitView(N);
    RasterView spot;  // looks down −Z from the origin, cube-face orientation
    spot.projection = glm::perspective(1.0, 1.0, 0.5, 5.0);
    spot.width = spot.height = N;
    spot.row_zero_ndc_y = -1;
    RasterView point = spot;
    point.depth = DepthKind::Radial;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    Scene scene;
    scene.materials.push_back({});
    for (int k = 0; k < 3500; ++k) {
        const double z = -1.5 - U(rng), x = (1.8 * U(rng) - 0.9) * -z * 0.5, y = (1.8 * U(rng) - 0.9) * -z * 0.5;
        const double size = 0.003 + 0.2 * std::pow(U(rng), 3.0);  // a texel is 2/48 = 0.042 at z = −2
        SceneTriangle t;
        for (glm::dvec3& v : t.p) v = glm::dvec3(x, y, z) + size * glm::dvec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5);
        scene.triangles.push_back(t);
    }
    for (const RasterView* rv : {&ortho, &spot, &point}) {
        auto z = rasterizeDepth(scene, *rv);
        ASSERT_TRUE(z.ok());
        int covered = 0;
        for (int j = 0; j < N; ++j)
            for (int i = 0; i < N; ++i) {
                glm::dvec3 o, d;
                texelRay(*rv, i, j, o, d);
                double t = std::numeric_limits<double>::infinity();
                for (const SceneTriangle& tri : scene.triangles) t = std::min(t, rayTriangle(o, d, tri));
                const double got = (*z)[std::size_t(j) * N + i];
                ASSERT_EQ(std::isfinite(got), std::isfinite(t)) << i << "," << j;
                if (!std::isfinite(t)) continue;
                ++covered;
                const double expect = rv->depth == DepthKind::Radial ? t : -(rv->view * glm::dvec4(o + t * d, 1.0)).z;
                ASSERT_NEAR(got, expect, kDepthRel * expect) << i << "," << j;
            }
        EXPECT_GT(covered, N * N / 4);
        EXPECT_LT(covered, N * N * 9 / 10);  // gaps between the triangles are seen too
    }
}

// A box floating over the ground, a slanted sun: ground points are in shadow by the map
// (shadowMatrix, recommended bias) exactly where the analytic projection of the box says so,
// except within two texels of the footprint's outline.
TEST(ShadowRaster, BoxOverGroundFootprint) {
    const glm::dvec3 lo(-0.5, 0.5, -0.5), hi(0.5, 1.5, 0.5);
    test::GltfBuilder b;
    std::vector<glm::vec3> p;
    std::vector<std::uint32_t> idx;
    test::appendQuad(p, idx, {0, 0, 0}, {3, 0, 0}, {0, 0, -3});
    test::appendBox(p, idx, glm::vec3(lo), glm::vec3(hi));
    b.addNode({{"mesh", b.addTriangles(p, idx)}});
    Scene scene = loadOrDie(b.write(scratch("boxground"), "scene"));
    const glm::dvec3 d = glm::normalize(glm::dvec3(1, -2, 0.5));
    MapPlan m = planOne(scene, commandLineLight(LightKind::Directional, {}, d), 512);
    auto z = rasterizeDepth(scene, m.raster);
    ASSERT_TRUE(z.ok());
    const glm::dmat4 S = shadowMatrix(m);
    const double s = m.texel_world_size;
    auto analytic = [&](glm::dvec3 g) {  // slab test of the ray toward the light
        glm::dvec3 dir = -d;
        double t0 = 0, t1 = 1e30;
        for (int a = 0; a < 3; ++a) {
            double ta = (lo[a] - g[a]) / dir[a], tb = (hi[a] - g[a]) / dir[a];
            t0 = std::max(t0, std::min(ta, tb));
            t1 = std::min(t1, std::max(ta, tb));
        }
        return t0 <= t1;
    };
    const glm::dvec3 n(0, 1, 0);
    const double cos_t = glm::dot(n, -d), tan_t = std::sqrt(1 - cos_t * cos_t) / cos_t;
    int disagree = 0, near_edge = 0, shadowed = 0;
    for (int a = 0; a < 240; ++a)
        for (int c = 0; c < 240; ++c) {
            glm::dvec3 g(-2.9 + 5.8 * (a + 0.5) / 240, 0.0, -2.9 + 5.8 * (c + 0.5) / 240);
            glm::dvec3 pp = g + n * (m.bias_normal * s);
            glm::dvec4 q = S * glm::dvec4(pp, 1.0);
            int i = int(std::floor(q.x / q.w * 512)), j = int(std::floor(q.y / q.w * 512));
            ASSERT_TRUE(i >= 0 && i < 512 && j >= 0 && j < 512);
            double ref = (*z)[std::size_t(j) * 512 + i];
            bool map_shadow = q.z - (m.bias_constant + m.bias_slope * s * std::min(tan_t, 10.0)) > ref;
            bool truth = analytic(g);
            shadowed += truth;
            if (map_shadow == truth) continue;
            // allowed only near the outline: the analytic answer flips within 2 texels (on the ground)
            bool edge = false;
            double r = 2.0 * s / cos_t;
            for (int k = 0; k < 16 && !edge; ++k) {
                double ang = k * 3.14159265358979323846 / 8;
                edge = analytic(g + r * glm::dvec3(std::cos(ang), 0, std::sin(ang))) != truth;
            }
            ++disagree;
            near_edge += edge;
        }
    EXPECT_GT(shadowed, 240 * 240 / 50);
    EXPECT_EQ(disagree, near_edge) << "disagreements away from the footprint outline";
    EXPECT_LT(disagree, 240 * 240 / 100);
}

}  // namespace
}  // namespace probe
