// SPDX-License-Identifier: Apache-2.0
// Hostile glTF documents (docs/shadowbake.md#scene): wrongly typed properties anywhere, indices
// out of range, accessor counts the data does not back, deep JSON nesting, image bombs and
// references outside a confined directory tree all fail with exit-2 errors naming the JSON path,
// before anything the file does not pay for is allocated. Every file is written by the test into
// its own scratch directory.
#include <probe/gltf_scene.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <stb_image_write.h>

#include "scene/gltf_test_util.h"

namespace probe {
namespace {

using nlohmann::json;

std::string scratch(const std::string& name) {
    return std::string(PROBE_BUILD_DIR) + "/test_scratch/gltf_hostile/" + name;
}

const std::vector<glm::vec3> kTri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

void oneTriangle(test::GltfBuilder& b) { b.addNode({{"mesh", b.addTriangles(kTri, {0, 1, 2})}}); }

Result<Scene> loadEdited(const std::string& name, const std::function<void(test::GltfBuilder&)>& edit,
                         const GltfLoadOptions& options = {}) {
    test::GltfBuilder b;
    oneTriangle(b);
    edit(b);
    return loadGltfScene(b.write(scratch(name), "s"), options);
}

void expectInvalid(const Result<Scene>& r, const std::string& needle, const std::string& name,
                   ErrorCode code = ErrorCode::InputInvalid) {
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_EQ(int(r.error().code), int(code)) << name << ": " << r.error().message;
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << name << ": " << r.error().message;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << name;
}

struct Case {
    const char* name;
    std::function<void(test::GltfBuilder&)> edit;
    const char* needle;
};

TEST(GltfHostile, WronglyTypedPropertiesAnywhereNameTheirPath) {
    const std::vector<Case> cases = {
        {"normal_scale",
         [](test::GltfBuilder& b) {
             b.doc["textures"] = {json::object()};
             b.doc["materials"] = {{{"normalTexture", {{"index", 0}, {"scale", "big"}}}}};
         },
         "materials[0].normalTexture.scale must be a number"},
        {"occlusion_strength",
         [](test::GltfBuilder& b) {
             b.doc["textures"] = {json::object()};
             b.doc["materials"] = {{{"occlusionTexture", {{"index", 0}, {"strength", true}}}}};
         },
         "materials[0].occlusionTexture.strength must be a number"},
        {"emissive_length",
         [](test::GltfBuilder& b) {
             b.doc["materials"] = {{{"emissiveFactor", {1, 1}}}};
         },
         "materials[0].emissiveFactor must have 3 elements"},
        {"wrap_enum",
         [](test::GltfBuilder& b) {
             b.doc["samplers"] = {{{"wrapS", 1234}}};
         },
         "samplers[0].wrapS 1234 is not"},
        {"accessor_type", [](test::GltfBuilder& b) { b.doc["accessors"][0]["type"] = "VEC5"; },
         "accessors[0].type 'VEC5' is not"},
        {"animation_path",
         [](test::GltfBuilder& b) {
             b.doc["animations"] = {{{"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", 3}}}}}},
                                     {"samplers", {{{"input", 0}, {"output", 0}}}}}};
         },
         "animations[0].channels[0].target.path must be a string"},
        {"camera_yfov",
         [](test::GltfBuilder& b) {
             b.doc["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", "wide"}}}}};
         },
         "cameras[0].perspective.yfov must be a number"},
        {"asset_version", [](test::GltfBuilder& b) { b.doc["asset"]["version"] = 2; },
         "asset.version must be a string"},
        {"target_index",
         [](test::GltfBuilder& b) {
             b.doc["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", -1}}};
         },
         "meshes[0].primitives[0].targets[0].POSITION must be a non-negative integer"},
        {"node_extensions", [](test::GltfBuilder& b) { b.doc["nodes"][0]["extensions"] = 3; },
         "nodes[0].extensions must be an object"},
        {"buffer_view_stride", [](test::GltfBuilder& b) { b.doc["bufferViews"][0]["byteStride"] = "4"; },
         "bufferViews[0].byteStride must be a non-negative integer"},
        {"image_uri",
         [](test::GltfBuilder& b) {
             b.doc["images"] = {{{"uri", 7}}};
         },
         "images[0].uri must be a string"},
        {"light_intensity",
         [](test::GltfBuilder& b) {
             b.addLight({{"type", "point"}, {"intensity", "high"}});
         },
         "extensions.KHR_lights_punctual.lights[0].intensity must be a number"},
    };
    for (const Case& c : cases) expectInvalid(loadEdited(c.name, c.edit), c.needle, c.name);
}

TEST(GltfHostile, IndicesOutOfRangeAreInvalidWithTheirPath) {
    const std::vector<Case> cases = {
        {"mesh_2_32", [](test::GltfBuilder& b) { b.doc["nodes"][0]["mesh"] = 4294967296ULL; },
         "nodes[0].mesh: meshes[4294967296] does not exist"},
        {"scene_2_40", [](test::GltfBuilder& b) { b.doc["scene"] = 1ULL << 40; },
         "scene: scenes[1099511627776] does not exist"},
        {"default_scene", [](test::GltfBuilder& b) { b.doc["scene"] = 1; }, "scene: scenes[1] does not exist"},
        {"texture_source",
         [](test::GltfBuilder& b) {
             b.doc["textures"] = {{{"source", 7}}};
         },
         "textures[0].source: images[7] does not exist"},
        {"material_texture",
         [](test::GltfBuilder& b) {
             b.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 2}}}}}}};
         },
         "materials[0].pbrMetallicRoughness.baseColorTexture.index: textures[2] does not exist"},
        {"skin_joint",
         [](test::GltfBuilder& b) {
             b.doc["skins"] = {{{"joints", {0, 9}}}};
         },
         "skins[0].joints[1]: nodes[9] does not exist"},
        {"attribute", [](test::GltfBuilder& b) { b.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 40; },
         "meshes[0].primitives[0].attributes.NORMAL: accessors[40] does not exist"},
        {"light", [](test::GltfBuilder& b) { b.doc["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 0; },
         "nodes[0].extensions.KHR_lights_punctual.light: extensions.KHR_lights_punctual.lights[0] does not exist"},
        {"sparse_count",
         [](test::GltfBuilder& b) {
             b.doc["accessors"][0]["sparse"] = {{"count", 1ULL << 33},
                                                {"indices", {{"bufferView", 0}, {"componentType", 5125}}},
                                                {"values", {{"bufferView", 0}}}};
         },
         "accessors[0].sparse.count 8589934592 is larger than"},
    };
    for (const Case& c : cases) expectInvalid(loadEdited(c.name, c.edit), c.needle, c.name);
    // A scene asked for by the caller that does not exist stays a usage error.
    GltfLoadOptions o;
    o.scene = 3;
    expectInvalid(loadEdited(
                      "option_scene", [](test::GltfBuilder&) {}, o),
                  "scene 3 does not exist", "option_scene", ErrorCode::InvalidArgument);
}

TEST(GltfHostile, AccessorCountsAreCheckedAgainstTheDataBeforeAllocating) {
    // 2^31 VEC3 floats claimed on the 36-byte view of the triangle: would be 51 GB of doubles
    expectInvalid(loadEdited("count_2_31", [](test::GltfBuilder& b) { b.doc["accessors"][0]["count"] = 1ULL << 31; }),
                  "past the end", "count_2_31");
    // no bufferView: zeros the file does not pay for, bounded by the per-file budget
    expectInvalid(loadEdited("viewless",
                             [](test::GltfBuilder& b) {
                                 b.doc["accessors"][0].erase("bufferView");
                                 b.doc["accessors"][0]["count"] = 20000000;
                             }),
                  "without a bufferView exceeds the budget", "viewless");
    // a small view-less accessor is fine (all three corners at the origin: no triangle area,
    // but a triangle)
    auto small = loadEdited("viewless_small", [](test::GltfBuilder& b) { b.doc["accessors"][0].erase("bufferView"); });
    ASSERT_TRUE(small.ok()) << small.error().message;
    EXPECT_EQ(small->triangles.size(), 1u);
}

json nested(int depth) {
    json v = json::array();
    for (int i = 1; i < depth; ++i) v = json::array({v});
    return v;
}

TEST(GltfHostile, DeepNestingIsRefusedBeforeTinygltfSeesIt) {
    // 10^5 nested arrays in extras: written as text (nlohmann would recurse to dump them)
    test::GltfBuilder b;
    oneTriangle(b);
    std::string path = b.write(scratch("deep"), "s");
    std::string text;
    {
        std::ifstream f(path);
        text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
    const std::size_t brace = text.rfind('}');
    text = text.substr(0, brace) + ",\"extras\":" + std::string(100000, '[') + std::string(100000, ']') + "}";
    std::ofstream(path, std::ios::binary) << text;
    expectInvalid(loadGltfScene(path), "deeper than 64 levels", "deep");
    // within the limit: loads
    auto ok = loadEdited("shallow", [](test::GltfBuilder& g) { g.doc["extras"] = nested(60); });
    ASSERT_TRUE(ok.ok()) << ok.error().message;
}

void writeBytes(const std::string& path, const std::vector<unsigned char>& bytes) {
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

std::vector<unsigned char> png(int w, int h) {
    std::vector<unsigned char> rgba(std::size_t(w) * h * 4, 200), out;
    stbi_write_png_to_func(
        [](void* ctx, void* data, int size) {
            auto* o = static_cast<std::vector<unsigned char>*>(ctx);
            o->insert(o->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
        },
        &out, w, h, 4, rgba.data(), w * 4);
    return out;
}

// A PNG signature and IHDR claiming w × h, and nothing else.
std::vector<unsigned char> pngHeader(std::uint32_t w, std::uint32_t h) {
    std::vector<unsigned char> p = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
    for (std::uint32_t v : {w, h})
        for (int s = 24; s >= 0; s -= 8) p.push_back((unsigned char)(v >> s));
    for (unsigned char c : {8, 6, 0, 0, 0, 0, 0, 0, 0}) p.push_back(c);
    return p;
}

// A MASK material (and, when `color`, an OPAQUE one) on texture 0 = images[0] = `image0`;
// images 1..15 are never used.
void maskScene(test::GltfBuilder& b, bool color) {
    b.doc["materials"] = {{{"alphaMode", "MASK"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    if (color) b.doc["materials"].push_back({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    b.doc["textures"] = {{{"source", 0}}};
    b.doc["images"] = {{{"uri", "image0.png"}}};
    for (int i = 1; i < 16; ++i) b.doc["images"].push_back({{"uri", "unused.png"}});
    b.doc["meshes"][0]["primitives"][0]["material"] = 0;
}

TEST(GltfHostile, ImagesAreDecodedOnlyWhenUsedAndWithinThePixelBudget) {
    const std::string dir = scratch("images");
    writeBytes(dir + "/unused.png", pngHeader(8192, 8192));  // would be 4 GB decoded, 15 times
    writeBytes(dir + "/image0.png", png(4, 4));
    auto load = [&](bool color, const GltfLoadOptions& o) {
        test::GltfBuilder b;
        oneTriangle(b);
        maskScene(b, color);
        return loadGltfScene(b.write(dir, "s"), o);
    };
    // unused images are not decoded (the header-only ones could not be)
    GltfLoadOptions o;
    auto s = load(true, o);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ(s->textures.size(), 1u);
    EXPECT_EQ(s->color_textures.size(), 1u);
    // one decode serves colour and alpha: 16 pixels of budget suffice for both
    o.max_texture_pixels = 16;
    s = load(true, o);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ(s->textures[0].width, 4);
    o.max_texture_pixels = 15;
    expectInvalid(load(false, o), "images[0] is 4x4 = 16 pixels", "budget");
    // without colour textures only the mask is decoded
    o = {};
    o.color_textures = false;
    s = load(true, o);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_TRUE(s->color_textures.empty());
    EXPECT_EQ(s->materials[2].color_texture, -1);
    // dimensions are checked from the header, before decoding (the header-only file could not be
    // decoded: the error would be "could not be decoded")
    writeBytes(dir + "/image0.png", pngHeader(8192, 8192));
    o = {};
    o.max_texture_pixels = 1 << 24;
    expectInvalid(load(false, o), "images[0] is 8192x8192 = 67108864 pixels", "bomb");
}

TEST(GltfHostile, ConfineToRefusesReferencedFilesOutsideTheTree) {
    const std::string dir = scratch("confine");
    std::filesystem::remove_all(dir);
    test::GltfBuilder b;
    oneTriangle(b);
    b.write(dir, "s");  // dir/s.gltf and dir/s.bin
    json doc = b.doc;
    doc["buffers"] = {{{"byteLength", b.bin.size()}, {"uri", "../s.bin"}}};
    std::filesystem::create_directories(dir + "/sub");
    const std::string path = dir + "/sub/up.gltf";
    std::ofstream(path) << doc.dump();
    ASSERT_TRUE(loadGltfScene(path).ok());  // `..` is followed without confinement
    GltfLoadOptions o;
    o.confine_to = dir + "/sub";
    expectInvalid(loadGltfScene(path, o), "lies outside", "up");
    o.confine_to = dir;
    ASSERT_TRUE(loadGltfScene(path, o).ok());
    // a symbolic link inside the tree to a file outside it is outside
    std::filesystem::create_symlink("../s.bin", dir + "/sub/link.bin");
    doc["buffers"][0]["uri"] = "link.bin";
    std::ofstream(path) << doc.dump();
    o.confine_to = dir + "/sub";
    expectInvalid(loadGltfScene(path, o), "lies outside", "link");
    o.confine_to = dir + "/missing";
    expectInvalid(loadGltfScene(path, o), "does not exist", "missing_root", ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace probe
