// SPDX-License-Identifier: Apache-2.0
// glTF loading: every geometry feature of docs/shadowbake.md#scene on scenes written by the test, the shared
// samples, and the bad inputs that must fail with a clear error.
#include <probe/gltf_scene.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "scene/gltf_test_util.h"

namespace probe {
namespace {

using nlohmann::json;
// Positions go through float32 in the file and double in the loader.
constexpr double kPosTol = 1e-6;

std::string scratch(const std::string& name) {
    return std::string(PROBE_BUILD_DIR) + "/test_scratch/gltf_scene/" + name;
}
std::string sharedGltf(const std::string& rel) { return std::string(PROBE_SHARED_DATA_DIR) + "/gltf/" + rel; }

void expectVec(const glm::dvec3& a, const glm::dvec3& b) {
    EXPECT_NEAR(a.x, b.x, kPosTol);
    EXPECT_NEAR(a.y, b.y, kPosTol);
    EXPECT_NEAR(a.z, b.z, kPosTol);
}

const std::vector<glm::vec3> kTri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

TEST(GltfScene, HierarchyTrsAndMatrix) {
    test::GltfBuilder b;
    int mesh = b.addTriangles(kTri, {});
    int child =
        b.addNode({{"mesh", mesh}, {"rotation", {0, 0, std::sqrt(0.5), std::sqrt(0.5)}}, {"scale", {2, 2, 2}}}, false);
    json m = json::array({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1});
    b.addNode({{"matrix", m}, {"children", {child}}});
    auto s = loadGltfScene(b.write(scratch("hier"), "s"));
    ASSERT_TRUE(s.ok()) << s.error().message;
    ASSERT_EQ(s->triangles.size(), 1u);
    // rotate +90° about Z then scale 2 then translate +10 x: (1,0,0) → (0,2,0) + (10,0,0)
    expectVec(s->triangles[0].p[0], {10, 0, 0});
    expectVec(s->triangles[0].p[1], {10, 2, 0});
    expectVec(s->triangles[0].p[2], {8, 0, 0});
}

TEST(GltfScene, NegativeScaleReversesWinding) {
    test::GltfBuilder b;
    int mesh = b.addTriangles(kTri, {});
    b.addNode({{"mesh", mesh}, {"scale", {-1, 1, 1}}});
    auto s = loadGltfScene(b.write(scratch("negscale"), "s"));
    ASSERT_TRUE(s.ok());
    const auto& t = s->triangles[0];
    // the mirrored triangle still faces +Z (counter-clockwise seen from +Z) after the reversal
    glm::dvec3 n = glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
    EXPECT_GT(n.z, 0.0);
    expectVec(t.p[0], {0, 0, 0});
    expectVec(t.p[1], {0, 1, 0});
    expectVec(t.p[2], {-1, 0, 0});
}

TEST(GltfScene, StripFanAndUnindexed) {
    test::GltfBuilder b;
    std::vector<glm::vec3> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
    int pa = b.addPositions(v);
    int strip = b.addMesh({{"attributes", {{"POSITION", pa}}}, {"mode", 5}});
    int fan = b.addMesh({{"attributes", {{"POSITION", pa}}}, {"mode", 6}, {"indices", b.addIndices({0, 1, 3, 2})}});
    int pts = b.addMesh({{"attributes", {{"POSITION", pa}}}, {"mode", 0}});
    b.addNode({{"mesh", strip}});
    b.addNode({{"mesh", fan}});
    b.addNode({{"mesh", pts}});
    auto s = loadGltfScene(b.write(scratch("stripfan"), "s"));
    ASSERT_TRUE(s.ok());
    ASSERT_EQ(s->triangles.size(), 3u + 2u);  // strip of 5 → 3, fan of 4 → 2, points skipped
    // glTF §3.7.2.1: strip triangle i = (v_i, v_{i+1+i%2}, v_{i+2−i%2}); fan = (v_{i+1}, v_{i+2}, v_0)
    expectVec(s->triangles[1].p[0], v[2]);
    expectVec(s->triangles[1].p[1], v[1]);
    expectVec(s->triangles[1].p[2], v[3]);
    expectVec(s->triangles[3].p[0], v[1]);
    expectVec(s->triangles[3].p[1], v[3]);
    expectVec(s->triangles[3].p[2], v[0]);
    ASSERT_EQ(s->notes.size(), 1u);
    EXPECT_NE(s->notes[0].find("POINTS"), std::string::npos);
}

TEST(GltfScene, SparseAccessorWithoutBufferView) {
    test::GltfBuilder b;
    std::vector<std::uint16_t> sidx = {0, 2};
    std::vector<glm::vec3> sval = {{5, 0, 0}, {0, 7, 0}};
    int ib = b.addBufferView(sidx.data(), 4), vb = b.addBufferView(sval.data(), sizeof(glm::vec3) * 2);
    int acc = b.addAccessor(-1, 5126, 3, "VEC3");
    b.doc["accessors"][acc]["sparse"] = {
        {"count", 2}, {"indices", {{"bufferView", ib}, {"componentType", 5123}}}, {"values", {{"bufferView", vb}}}};
    b.addNode({{"mesh", b.addMesh({{"attributes", {{"POSITION", acc}}}})}});
    auto s = loadGltfScene(b.write(scratch("sparse"), "s"));
    ASSERT_TRUE(s.ok()) << s.error().message;
    expectVec(s->triangles[0].p[0], {5, 0, 0});
    expectVec(s->triangles[0].p[1], {0, 0, 0});
    expectVec(s->triangles[0].p[2], {0, 7, 0});
}

TEST(GltfScene, QuantizedAndInterleavedPositions) {
    test::GltfBuilder b;
    b.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
    b.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
    // normalized SHORT positions (×1/32767) interleaved with 4 bytes of other data: stride 12
    struct V {
        std::int16_t p[3];
        std::int16_t pad;
        std::uint32_t other;
    };
    std::vector<V> vs = {{{0, 0, 0}, 0, 1u}, {{32767, 0, 0}, 0, 2u}, {{0, -32767, 16384}, 0, 3u}};
    int bv = b.addBufferView(vs.data(), vs.size() * sizeof(V), sizeof(V));
    int acc = b.addAccessor(bv, 5122, 3, "VEC3", 0, true);
    // unnormalized UNSIGNED_BYTE positions
    std::vector<std::uint8_t> ub = {0, 0, 0, 0, 3, 0, 0, 0, 200, 0, 0, 0};
    int bv2 = b.addBufferView(ub.data(), ub.size(), 4);
    int acc2 = b.addAccessor(bv2, 5121, 3, "VEC3");
    b.addNode({{"mesh", b.addMesh({{"attributes", {{"POSITION", acc}}}})}, {"scale", {2, 2, 2}}});
    b.addNode({{"mesh", b.addMesh({{"attributes", {{"POSITION", acc2}}}})}});
    auto s = loadGltfScene(b.write(scratch("quant"), "s"));
    ASSERT_TRUE(s.ok()) << s.error().message;
    expectVec(s->triangles[0].p[1], {2, 0, 0});
    expectVec(s->triangles[0].p[2], {0, -2, 2 * 16384.0 / 32767.0});
    expectVec(s->triangles[1].p[1], {3, 0, 0});
    expectVec(s->triangles[1].p[2], {200, 0, 0});
}

TEST(GltfScene, MorphWeightsNodeThenMeshThenZero) {
    for (int variant = 0; variant < 3; ++variant) {
        test::GltfBuilder b;
        int pa = b.addPositions(kTri);
        int ta = b.addPositions({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
        json mesh = {{"primitives", {{{"attributes", {{"POSITION", pa}}}, {"targets", {{{"POSITION", ta}}}}}}}};
        if (variant <= 1) mesh["weights"] = {0.25};
        b.doc["meshes"].push_back(mesh);
        json node = {{"mesh", 0}};
        if (variant == 0) node["weights"] = {0.5};
        b.addNode(node);
        auto s = loadGltfScene(b.write(scratch("morph" + std::to_string(variant)), "s"));
        ASSERT_TRUE(s.ok()) << s.error().message;
        double expect = variant == 0 ? 0.5 : (variant == 1 ? 0.25 : 0.0);
        EXPECT_NEAR(s->triangles[0].p[1].z, expect, kPosTol) << variant;
    }
}

TEST(GltfScene, SkinningUsesJointsAndInverseBindIgnoringNodeTransform) {
    test::GltfBuilder b;
    int pa = b.addPositions(kTri);
    std::vector<std::uint8_t> joints = {0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0};
    std::vector<float> weights = {1, 0, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0};
    int ja = b.addAccessor(b.addBufferView(joints.data(), joints.size()), 5121, 3, "VEC4");
    int wa = b.addAccessor(b.addBufferView(weights.data(), weights.size() * 4), 5126, 3, "VEC4");
    // joint 0 at translation (0,0,5), joint 1 at (0,0,5) + (3,0,0); inverse binds undo (1,0,0)
    std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0,  0, 0, 1,
                              1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 1};
    int ia = b.addAccessor(b.addBufferView(ibm.data(), ibm.size() * 4), 5126, 2, "MAT4");
    int mesh = b.addMesh({{"attributes", {{"POSITION", pa}, {"JOINTS_0", ja}, {"WEIGHTS_0", wa}}}});
    int j1 = b.addNode({{"translation", {3, 0, 0}}}, false);
    int j0 = b.addNode({{"translation", {0, 0, 5}}, {"children", {j1}}});
    b.doc["skins"].push_back({{"joints", {j0, j1}}, {"inverseBindMatrices", ia}});
    b.addNode({{"mesh", mesh}, {"skin", 0}, {"translation", {100, 100, 100}}});
    auto s = loadGltfScene(b.write(scratch("skin"), "s"));
    ASSERT_TRUE(s.ok()) << s.error().message;
    // v0: joint 0 → (0,0,5); v1 (1,0,0): ½ joint0 (1,0,5) + ½ joint1 ((0,0,0)+(3,0,5)) = (2,0,5); v2: joint 1 → (2,1,5)
    expectVec(s->triangles[0].p[0], {0, 0, 5});
    expectVec(s->triangles[0].p[1], {2, 0, 5});
    expectVec(s->triangles[0].p[2], {2, 1, 5});
}

TEST(GltfScene, AlphaMaskConstantAndTexture) {
    // constant alpha below the cutoff: the primitive never covers and is dropped
    test::GltfBuilder b;
    b.doc["materials"] = {
        {{"alphaMode", "MASK"}, {"alphaCutoff", 0.5}, {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.4}}}}},
        {{"alphaMode", "BLEND"}}};
    b.addNode({{"mesh", b.addTriangles(kTri, {}, 0)}});
    b.addNode({{"mesh", b.addTriangles(kTri, {}, 1)}});
    b.addNode({{"mesh", b.addTriangles(kTri, {}, -1)}});
    std::string path = b.write(scratch("mask"), "s");
    auto s = loadGltfScene(path);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->triangles.size(), 2u);
    GltfLoadOptions skip;
    skip.skip_blend = true;
    auto s2 = loadGltfScene(path, skip);
    ASSERT_TRUE(s2.ok());
    EXPECT_EQ(s2->triangles.size(), 1u);
    // a texture whose left half is transparent: alphaCovers follows the interpolated UV
    Scene t;
    t.materials.push_back({});
    SceneMaterial m;
    m.alpha_mode = AlphaMode::Mask;
    m.texture = 0;
    t.materials.push_back(m);
    AlphaTexture tex;
    tex.width = 4;
    tex.height = 1;
    tex.alpha = {0, 0, 1, 1};
    tex.mag_filter = TextureFilter::Nearest;
    t.textures.push_back(tex);
    t.uvs.push_back({glm::dvec2(0, 0), glm::dvec2(1, 0), glm::dvec2(0, 1)});
    t.triangles.push_back({{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 1, 0});
    EXPECT_FALSE(alphaCovers(t, 0, 0.8, 0.1, 0.1));  // u = 0.1
    EXPECT_TRUE(alphaCovers(t, 0, 0.2, 0.7, 0.1));   // u = 0.7
    EXPECT_DOUBLE_EQ(sampleAlpha(tex, 0.6, 0.5), 1.0);
}

// metallicFactor and roughnessFactor as written, the glTF defaults (1, 1) when absent.
TEST(GltfScene, MetallicRoughnessFactors) {
    test::GltfBuilder b;
    b.doc["materials"] = {{{"pbrMetallicRoughness", {{"metallicFactor", 0.25}, {"roughnessFactor", 0.75}}}},
                          nlohmann::json::object()};
    b.addNode({{"mesh", b.addTriangles(kTri, {}, 0)}});
    b.addNode({{"mesh", b.addTriangles(kTri, {}, 1)}});
    auto s = loadGltfScene(b.write(scratch("metallic_roughness"), "s"));
    ASSERT_TRUE(s.ok()) << s.error().message;
    ASSERT_EQ(s->materials.size(), 3u);  // index 0: the default material of primitives without one
    EXPECT_EQ(s->materials[1].metallic, 0.25);
    EXPECT_EQ(s->materials[1].roughness, 0.75);
    for (size_t m : {0u, 2u}) {
        EXPECT_EQ(s->materials[m].metallic, 1.0) << m;
        EXPECT_EQ(s->materials[m].roughness, 1.0) << m;
    }
}

TEST(GltfScene, LightsAndCameras) {
    test::GltfBuilder b;
    b.addNode({{"mesh", b.addTriangles(kTri, {})}});
    int l = b.addLight({{"type", "spot"}, {"name", "Lamp"}, {"intensity", 5.0}, {"spot", {{"outerConeAngle", 0.5}}}});
    b.addNode({{"translation", {1, 2, 3}},
               {"rotation", {0, std::sqrt(0.5), 0, std::sqrt(0.5)}},
               {"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}});
    b.doc["cameras"] = {{{"type", "perspective"}, {"name", "Cam"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.05}}}}};
    b.addNode({{"camera", 0}});
    auto s = loadGltfScene(b.write(scratch("lights"), "s"));
    ASSERT_TRUE(s.ok()) << s.error().message;
    ASSERT_EQ(s->lights.size(), 1u);
    EXPECT_EQ(s->lights[0].name, "Lamp");
    EXPECT_EQ(s->lights[0].type, LightKind::Spot);
    EXPECT_EQ(s->lights[0].node, 1);
    EXPECT_DOUBLE_EQ(s->lights[0].outer_cone, 0.5);
    // +90° about Y: the light's −Z axis points to world −X
    expectVec(-glm::dvec3(s->lights[0].world[2]), {-1, 0, 0});
    ASSERT_EQ(s->cameras.size(), 1u);
    EXPECT_EQ(s->cameras[0].name, "Cam");
    EXPECT_DOUBLE_EQ(s->cameras[0].zfar, 0.0);
    EXPECT_DOUBLE_EQ(s->cameras[0].aspect, 0.0);
}

// ---------------------------------------------------------------------------------------------
// bad inputs

Error loadError(test::GltfBuilder& b, const std::string& name) {
    auto s = loadGltfScene(b.write(scratch(name), "s"));
    EXPECT_FALSE(s.ok()) << name;
    return s.ok() ? Error{} : s.error();
}

TEST(GltfSceneErrors, BadInputsFailWithOneLineMessages) {
    struct Case {
        const char* name;
        std::function<void(test::GltfBuilder&)> edit;
        ErrorCode code;
        const char* needle;
    };
    auto base = [](test::GltfBuilder& b) { b.addNode({{"mesh", b.addTriangles(kTri, {0, 1, 2})}}); };
    std::vector<Case> cases = {
        {"index_range",
         [&](test::GltfBuilder& b) {
             b.addNode({{"mesh", b.addTriangles(kTri, {0, 1, 7})}});
         },
         ErrorCode::InputInvalid, "out of range"},
        {"accessor_past",
         [&](test::GltfBuilder& b) {
             base(b);
             b.doc["accessors"][0]["count"] = 50;
         },
         ErrorCode::InputInvalid, "past the end"},
        {"view_past",
         [&](test::GltfBuilder& b) {
             base(b);
             b.doc["bufferViews"][0]["byteLength"] = 4000;
         },
         ErrorCode::InputInvalid, "past the end"},
        {"wrong_type_mesh",
         [&](test::GltfBuilder& b) {
             base(b);
             b.doc["nodes"][0]["mesh"] = "zero";
         },
         ErrorCode::InputInvalid, "nodes[0].mesh must be"},
        {"wrong_type_translation",
         [&](test::GltfBuilder& b) {
             base(b);
             b.doc["nodes"][0]["translation"] = {1, "a", 2};
         },
         ErrorCode::InputInvalid, "translation"},
        {"wrong_type_nodes",
         [&](test::GltfBuilder& b) {
             base(b);
             b.doc["nodes"] = 3;
         },
         ErrorCode::InputInvalid, "nodes must be"},
        {"cycle",
         [&](test::GltfBuilder& b) {
             base(b);
             b.addNode({{"children", {2}}}, false);
             b.addNode({{"children", {1}}}, false);
         },
         ErrorCode::InputInvalid, "cycle"},
        {"two_parents",
         [&](test::GltfBuilder& b) {
             base(b);
             b.addNode({{"children", {0}}}, false);
             b.addNode({{"children", {0}}}, false);
         },
         ErrorCode::InputInvalid, "two parents"},
        {"nan",
         [&](test::GltfBuilder& b) {
             b.addNode({{"mesh",
                         b.addTriangles({{0, 0, 0}, {std::numeric_limits<float>::quiet_NaN(), 0, 0}, {0, 1, 0}}, {})}});
             b.doc["accessors"][0].erase("min");
             b.doc["accessors"][0].erase("max");
         },
         ErrorCode::InputInvalid, "NaN/Inf"},
        {"inf",
         [&](test::GltfBuilder& b) {
             b.addNode({{"mesh",
                         b.addTriangles({{0, 0, 0}, {std::numeric_limits<float>::infinity(), 0, 0}, {0, 1, 0}}, {})}});
             b.doc["accessors"][0].erase("min");
             b.doc["accessors"][0].erase("max");
         },
         ErrorCode::InputInvalid, "NaN/Inf"},
        {"empty_scene", [&](test::GltfBuilder&) {}, ErrorCode::InputInvalid, "no triangles"},
        {"no_scenes",
         [&](test::GltfBuilder& b) {
             base(b);
             b.doc.erase("scenes");
             b.doc.erase("scene");
         },
         ErrorCode::InputInvalid, "no scenes"},
        {"missing_mesh",
         [&](test::GltfBuilder& b) {
             b.addNode({{"mesh", 3}});
         },
         ErrorCode::InputInvalid, "does not exist"},
        {"draco",
         [&](test::GltfBuilder& b) {
             base(b);
             b.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
         },
         ErrorCode::Unsupported, "KHR_draco_mesh_compression"},
        {"meshopt",
         [&](test::GltfBuilder& b) {
             base(b);
             b.doc["extensionsRequired"] = {"EXT_meshopt_compression"};
         },
         ErrorCode::Unsupported, "EXT_meshopt_compression"},
    };
    for (auto& c : cases) {
        test::GltfBuilder b;
        c.edit(b);
        Error e = loadError(b, c.name);
        EXPECT_EQ(int(e.code), int(c.code)) << c.name << ": " << e.message;
        EXPECT_NE(e.message.find(c.needle), std::string::npos) << c.name << ": " << e.message;
        EXPECT_EQ(e.message.find('\n'), std::string::npos) << c.name;
    }
    // missing .bin, not a glTF, truncated GLB
    {
        test::GltfBuilder b;
        base(b);
        std::string p = b.write(scratch("missing_bin"), "s");
        std::filesystem::remove(scratch("missing_bin") + "/s.bin");
        auto s = loadGltfScene(p);
        ASSERT_FALSE(s.ok());
        EXPECT_EQ(int(s.error().code), int(ErrorCode::InputUnreadable)) << s.error().message;
        EXPECT_EQ(s.error().message.find('\n'), std::string::npos) << s.error().message;
    }
    for (const char* junk : {"not json at all", "glTF\x02\0\0\0"}) {
        std::string p = scratch("junk.gltf");
        std::filesystem::create_directories(scratch(""));
        std::ofstream(p, std::ios::binary) << std::string(junk, junk[0] == 'g' ? 8 : std::strlen(junk));
        auto s = loadGltfScene(p);
        ASSERT_FALSE(s.ok());
        EXPECT_EQ(int(s.error().code), int(ErrorCode::InputUnreadable)) << s.error().message;
    }
    auto missing = loadGltfScene(scratch("does_not_exist.gltf"));
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(int(missing.error().code), int(ErrorCode::InputUnreadable));
}

// Every listed third-party sample loads (with the expected triangle count where the sample
// documents it) or fails with the documented error.
TEST(GltfSamples, LoadOrFailAsDocumented) {
    if (!std::filesystem::exists(sharedGltf("Box/glTF/Box.gltf"))) GTEST_SKIP() << "shared glTF samples absent";
    struct S {
        const char* file;
        long long triangles;  // -1: any positive count
    };
    const S ok[] = {{"Box/glTF/Box.gltf", 12},
                    {"Box/glTF-Binary/Box.glb", 12},
                    {"Box/glTF-Embedded/Box.gltf", 12},
                    {"BoxInterleaved/glTF/BoxInterleaved.gltf", 12},
                    {"BoxInterleaved/glTF-Binary/BoxInterleaved.glb", 12},
                    {"BoxTextured/glTF/BoxTextured.gltf", 12},
                    {"SimpleSparseAccessor/glTF/SimpleSparseAccessor.gltf", 12},
                    {"SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf", 12},
                    {"SimpleMeshes/glTF/SimpleMeshes.gltf", -1},
                    {"2CylinderEngine/glTF-Binary/2CylinderEngine.glb", -1},
                    {"Fox/glTF-Binary/Fox.glb", 576},
                    {"AnimatedMorphCube/glTF-Binary/AnimatedMorphCube.glb", 12},
                    {"SimpleMorph/glTF/SimpleMorph.gltf", 1},
                    {"BevyLights/DepthOfFieldExample.glb", -1},
                    {"BevyLights/Cubes.glb", -1},
                    {"RiggedSimple/glTF-Binary/RiggedSimple.glb", -1},
                    {"RiggedFigure/glTF-Binary/RiggedFigure.glb", -1},
                    {"CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb", -1},
                    {"Duck/glTF-Binary/Duck.glb", -1},
                    {"Cameras/glTF/Cameras.gltf", -1},
                    {"OrientationTest/glTF-Binary/OrientationTest.glb", -1},
                    {"TextureCoordinateTest/glTF/TextureCoordinateTest.gltf", -1}};
    for (const S& s : ok) {
        auto r = loadGltfScene(sharedGltf(s.file));
        ASSERT_TRUE(r.ok()) << s.file << ": " << r.error().message;
        if (s.triangles >= 0)
            EXPECT_EQ((long long)r->triangles.size(), s.triangles) << s.file;
        else
            EXPECT_GT(r->triangles.size(), 0u) << s.file;
    }
    for (int k = 0; k <= 12; ++k) {
        char name[96];
        std::snprintf(name, sizeof name, "AssetGenerator/Node_NegativeScale/Node_NegativeScale_%02d.gltf", k);
        auto r = loadGltfScene(sharedGltf(name));
        ASSERT_TRUE(r.ok()) << name << ": " << r.error().message;
        EXPECT_GT(r->triangles.size(), 0u) << name;
    }
    for (int k = 0; k <= 4; ++k) {
        char name[96];
        std::snprintf(name, sizeof name, "AssetGenerator/Buffer_Interleaved/Buffer_Interleaved_%02d.gltf", k);
        auto r = loadGltfScene(sharedGltf(name));
        ASSERT_TRUE(r.ok()) << name << ": " << r.error().message;
        EXPECT_EQ(r->triangles.size(), 2u) << name;
    }
    auto d = loadGltfScene(sharedGltf("2CylinderEngine-Draco/glTF-Draco/2CylinderEngine.gltf"));
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(int(d.error().code), int(ErrorCode::Unsupported));
    EXPECT_NE(d.error().message.find("KHR_draco_mesh_compression"), std::string::npos);
    // DepthOfFieldExample's KHR_lights_punctual sun
    auto dof = loadGltfScene(sharedGltf("BevyLights/DepthOfFieldExample.glb"));
    ASSERT_TRUE(dof.ok());
    ASSERT_EQ(dof->lights.size(), 1u);
    EXPECT_EQ(dof->lights[0].name, "Sun");
    EXPECT_EQ(dof->lights[0].type, LightKind::Directional);
}

}  // namespace
}  // namespace probe
