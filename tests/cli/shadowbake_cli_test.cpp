// SPDX-License-Identifier: Apache-2.0
// shadowbake end to end: outputs and their agreement with the JSON, exit codes and one-line
// errors, no partial outputs, --threads determinism, --depfile, --print-outputs, --manifest, the
// Draco sample.
#include <algorithm>
#include <cmath>
#include <functional>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <limits>
#include <map>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfMatrixAttribute.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "scene/gltf_test_util.h"

namespace {

using namespace probe::test;
namespace fs = std::filesystem;
using nlohmann::json;

std::string q(const std::string& s) { return "'" + s + "'"; }

// A ground plane, a box and a KHR sun rotated −60° about X.
std::string writeScene(const std::string& dir, const std::string& name, bool light = true) {
    GltfBuilder b;
    std::vector<glm::vec3> p;
    std::vector<std::uint32_t> idx;
    appendQuad(p, idx, {0, 0, 0}, {4, 0, 0}, {0, 0, -4});
    appendBox(p, idx, {-0.5f, 0.0f, -0.5f}, {0.5f, 1.0f, 0.5f});
    b.addNode({{"mesh", b.addTriangles(p, idx)}});
    if (light) {
        int l = b.addLight({{"type", "directional"}, {"name", "Sun"}, {"intensity", 3.0}});
        double a = -3.14159265358979323846 / 6;
        b.addNode({{"rotation", {std::sin(a), 0, 0, std::cos(a)}},
                   {"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}});
    }
    return b.write(dir, name);
}

struct ExrZ {
    int w = 0, h = 0;
    std::vector<float> z;
    Imath::M44f world_to_ndc;
};

ExrZ readZ(const std::string& path) {
    ExrZ r;
    Imf::InputFile f(path.c_str());
    auto dw = f.header().dataWindow();
    r.w = dw.max.x - dw.min.x + 1;
    r.h = dw.max.y - dw.min.y + 1;
    r.z.resize(std::size_t(r.w) * r.h);
    Imf::FrameBuffer fb;
    fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(r.z.data()), sizeof(float), sizeof(float) * r.w));
    f.setFrameBuffer(fb);
    f.readPixels(dw.min.y, dw.max.y);
    r.world_to_ndc = f.header().typedAttribute<Imf::M44fAttribute>("worldToNDC").value();
    return r;
}

TEST(ShadowbakeCli, WritesMapsAndJsonThatAgree) {
    std::string dir = scratchDir("sbcli_ok");
    std::string scene = writeScene(dir + "/in", "scene");
    fs::create_directories(dir + "/out");
    auto r = run(tool("shadowbake") + " " + q(scene) + " -o " + q(dir + "/out/s") + " --size 64 -q --planar 0,1,0,0");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(countFiles(dir + "/out"), 2);  // s.json + s_Sun_n1.exr, no temporaries
    json j = json::parse(slurp(dir + "/out/s.json"));
    EXPECT_EQ(j["generator"], "shadowbake 0.2.0");
    EXPECT_EQ(j["scene"], "scene.gltf");
    const json& m = j["lights"][0]["maps"][0];
    EXPECT_EQ(m["file"], "s_Sun_n1.exr");
    EXPECT_TRUE(j["lights"][0]["planar"].is_object());
    ExrZ e = readZ(dir + "/out/s_Sun_n1.exr");
    ASSERT_EQ(e.w, 64);
    // worldToNDC = the x and y rows (and w) of shadowMatrix, column-major copied into M44f::x
    for (int c = 0; c < 4; ++c) {
        EXPECT_FLOAT_EQ(e.world_to_ndc[c][0], float(m["shadowMatrix"][c * 4 + 0].get<double>()));
        EXPECT_FLOAT_EQ(e.world_to_ndc[c][1], float(m["shadowMatrix"][c * 4 + 1].get<double>()));
        EXPECT_FLOAT_EQ(e.world_to_ndc[c][3], float(m["shadowMatrix"][c * 4 + 3].get<double>()));
    }
    // the box top centre (0, 1, 0) through S lands on a texel holding (nearly) its own depth
    glm::dvec4 qv(0.0);
    for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k)
            qv[k] += m["shadowMatrix"][c * 4 + k].get<double>() * (c == 1 || c == 3 ? 1.0 : 0.0);
    int i = int(qv.x / qv.w * 64), jj = int(qv.y / qv.w * 64);
    // the texel centre is up to half a texel diagonal from the point; the top is tilted 30° to the
    // light: |Δdepth| ≤ s·tan30°·√2/2 < 0.5·s
    EXPECT_NEAR(e.z[std::size_t(jj) * 64 + i], qv.z, 0.5 * m["texelWorldSize"].get<double>());
}

TEST(ShadowbakeCli, ThreadsGiveIdenticalBytesAndPointFaces) {
    std::string dir = scratchDir("sbcli_threads");
    std::string scene = writeScene(dir + "/in", "scene", false);
    std::string base = tool("shadowbake") + " " + q(scene) + " --size 96 -q --point 0.3,2,0.1 --moments vsm";
    ASSERT_EQ(run(base + " --threads 1 -o " + q(dir + "/a")).exit_code, 0);
    ASSERT_EQ(run(base + " --threads 2 -o " + q(dir + "/b")).exit_code, 0);
    for (int f = 0; f < 6; ++f) {
        std::string fa = dir + "/a_point_f" + std::to_string(f) + ".exr",
                    fb = dir + "/b_point_f" + std::to_string(f) + ".exr";
        ASSERT_TRUE(fs::exists(fa)) << fa;
        EXPECT_EQ(slurp(fa), slurp(fb)) << f;
    }
    json ja = json::parse(slurp(dir + "/a.json")), jb = json::parse(slurp(dir + "/b.json"));
    ASSERT_EQ(ja["lights"][0]["maps"].size(), 6u);
    EXPECT_EQ(ja["lights"][0]["maps"][3]["depth"], "radial");
    EXPECT_EQ(ja["lights"][0]["maps"][3]["face"], 3);
    EXPECT_EQ(ja["lights"][0]["maps"][3]["rowZeroNdcY"], -1);
    EXPECT_FALSE(ja["lights"][0]["maps"][3].contains("shadowMatrix"));
    ja["lights"][0]["maps"][0]["file"] = jb["lights"][0]["maps"][0]["file"];
    EXPECT_EQ(ja["lights"][0]["maps"][0], jb["lights"][0]["maps"][0]);
}

// Every channel of an EXR, as float, by name.
std::map<std::string, std::vector<float>> readChannels(const std::string& path, Imf::Compression& compression) {
    Imf::InputFile f(path.c_str());
    compression = f.header().compression();
    auto dw = f.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    std::map<std::string, std::vector<float>> planes;
    Imf::FrameBuffer fb;
    for (auto c = f.header().channels().begin(); c != f.header().channels().end(); ++c) {
        auto& v = planes[c.name()];
        v.resize(std::size_t(w) * h);
        fb.insert(c.name(),
                  Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float), sizeof(float) * w));
    }
    f.setFrameBuffer(fb);
    f.readPixels(dw.min.y, dw.max.y);
    return planes;
}

// Each accepted codec keeps depth and moments bit for bit (docs/shadowbake.md#compression): the
// planes read back equal those of the uncompressed map, +inf texels (faces that see nothing)
// included; 96 rows span several line blocks of every codec (16 for zip, 32 for piz and b44).
TEST(ShadowbakeCli, EveryAcceptedCompressionKeepsDepthBitForBit) {
    std::string dir = scratchDir("sbcli_compression");
    std::string scene = writeScene(dir + "/in", "scene", false);
    for (std::string moments : {"vsm", "esm"}) {
        std::string base = tool("shadowbake") + " " + q(scene) + " --size 96 -q --point 0.3,2,0.1 --moments " + moments;
        ASSERT_EQ(run(base + " --compression none -o " + q(dir + "/none")).exit_code, 0);
        for (std::string codec : {"rle", "zips", "zip", "piz", "b44", "b44a", "dwaa", "dwab"}) {
            auto r = run(base + " --threads 2 --compression " + codec + " -o " + q(dir + "/" + codec));
            ASSERT_EQ(r.exit_code, 0) << codec << ": " << r.err;
            bool some_inf = false;
            for (int f = 0; f < 6; ++f) {
                const std::string face = "_point_f" + std::to_string(f) + ".exr";
                Imf::Compression ca, cb;
                auto a = readChannels(dir + "/none" + face, ca);
                auto b = readChannels(dir + "/" + codec + face, cb);
                EXPECT_EQ(ca, Imf::NO_COMPRESSION);
                EXPECT_NE(cb, Imf::NO_COMPRESSION) << codec;
                ASSERT_EQ(a.size(), moments == "vsm" ? 3u : 2u) << moments;  // Z, M1, M2 or Z, E
                ASSERT_EQ(b.size(), a.size());
                for (const auto& [name, plane] : a) {
                    ASSERT_EQ(b[name].size(), plane.size()) << codec << " " << name;
                    EXPECT_EQ(std::memcmp(b[name].data(), plane.data(), plane.size() * sizeof(float)), 0)
                        << codec << " " << moments << " face " << f << " channel " << name;
                    some_inf =
                        some_inf || std::any_of(plane.begin(), plane.end(), [](float v) { return std::isinf(v); });
                }
            }
            EXPECT_TRUE(some_inf);  // the test covers the empty texels
        }
    }
}

TEST(ShadowbakeCli, BadCompressionExits1ListingTheValidOnes) {
    std::string dir = scratchDir("sbcli_badcompression");
    std::string scene = writeScene(dir + "/in", "scene");
    const std::string valid = "choose one of none, rle, zips, zip, piz, b44, b44a, dwaa, dwab";
    for (std::string bad : {"pxr24", "zip2", "ZIP", ""}) {
        auto r =
            run(tool("shadowbake") + " " + q(scene) + " --size 8 -o " + q(dir + "/o") + " --compression " + q(bad));
        EXPECT_EQ(r.exit_code, 1) << bad;
        EXPECT_EQ(lineCount(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(valid), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(bad == "pxr24" ? "pxr24 is lossy on float depth" : "is not an EXR compression"),
                  std::string::npos)
            << r.err;
    }
    EXPECT_EQ(countFiles(dir), 1);  // only the input folder
}

TEST(ShadowbakeCli, DepfileEscapesSpacesAndDollars) {
    std::string dir = scratchDir("sbcli_dep");
    std::string scene = writeScene(dir + "/my $dir", "scene");
    auto r =
        run(tool("shadowbake") + " " + q(scene) + " -o " + q(dir + "/o") + " --size 8 -q --depfile " + q(dir + "/o.d"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string d = slurp(dir + "/o.d");
    EXPECT_EQ(d.rfind(dir + "/o.json:", 0), 0u) << d;
    EXPECT_NE(d.find("my\\ $$dir/scene.gltf"), std::string::npos) << d;
    EXPECT_NE(d.find("my\\ $$dir/scene.bin"), std::string::npos) << d;
}

// --print-outputs lists exactly the files a run writes (maps, depfile, JSON), and writes none.
TEST(ShadowbakeCli, PrintOutputsListsWhatARunWrites) {
    std::string dir = scratchDir("sbcli_print");
    std::string scene = writeScene(dir + "/in", "scene");
    fs::create_directories(dir + "/out");
    const std::string args =
        " " + q(scene) + " -o " + q(dir + "/out/s") + " --size 8 -q --point 0,2,0 --depfile " + q(dir + "/out/s.d");
    auto listed = run(tool("shadowbake") + args + " --print-outputs");
    ASSERT_EQ(listed.exit_code, 0) << listed.err;
    EXPECT_EQ(countFiles(dir + "/out"), 0);
    std::vector<std::string> want;
    for (int f = 0; f < 6; ++f) want.push_back(dir + "/out/s_point_f" + std::to_string(f) + ".exr");
    want.push_back(dir + "/out/s.d");
    want.push_back(dir + "/out/s.json");
    std::string expected;
    for (const std::string& w : want) expected += w + "\n";
    EXPECT_EQ(listed.out, expected);
    auto r = run(tool("shadowbake") + args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::string> written;
    for (const auto& e : fs::directory_iterator(dir + "/out")) written.push_back(e.path().string());
    std::sort(written.begin(), written.end());
    std::sort(want.begin(), want.end());
    EXPECT_EQ(written, want);
}

// --manifest: the sidecar under another name beside the maps; elsewhere it is a usage error.
TEST(ShadowbakeCli, ManifestNamesTheSidecar) {
    std::string dir = scratchDir("sbcli_manifest");
    std::string scene = writeScene(dir + "/in", "scene");
    fs::create_directories(dir + "/out");
    auto r = run(tool("shadowbake") + " " + q(scene) + " -o " + q(dir + "/out/s") + " --size 8 -q --manifest " +
                 q(dir + "/out/s.shadows.json") + " --depfile " + q(dir + "/out/s.d"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out/s.json"));
    json j = json::parse(slurp(dir + "/out/s.shadows.json"));
    EXPECT_EQ(j["lights"][0]["maps"][0]["file"], "s_Sun_n1.exr");
    EXPECT_EQ(slurp(dir + "/out/s.d").rfind(dir + "/out/s.shadows.json:", 0), 0u);
    auto bad = run(tool("shadowbake") + " " + q(scene) + " -o " + q(dir + "/out/t") + " --size 8 --manifest " +
                   q(dir + "/in/t.json"));
    EXPECT_EQ(bad.exit_code, 1);
    EXPECT_NE(bad.err.find("--manifest must be in the folder of the output prefix"), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(dir + "/out/t_Sun_n1.exr"));
}

TEST(ShadowbakeCli, BadInputsExit2WithOneLineAndNoOutputs) {
    std::string dir = scratchDir("sbcli_bad");
    struct Case {
        std::string name;
        std::function<void(GltfBuilder&)> edit;
    };
    auto base = [](GltfBuilder& b) {
        b.addNode({{"mesh", b.addTriangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2})}});
    };
    std::vector<Case> cases = {
        {"index",
         [&](GltfBuilder& b) {
             b.addNode({{"mesh", b.addTriangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 9})}});
         }},
        {"past",
         [&](GltfBuilder& b) {
             base(b);
             b.doc["accessors"][0]["byteOffset"] = 400;
         }},
        {"types",
         [&](GltfBuilder& b) {
             base(b);
             b.doc["nodes"][0]["children"] = "x";
         }},
        {"cycle",
         [&](GltfBuilder& b) {
             base(b);
             b.addNode({{"children", {2}}}, false);
             b.addNode({{"children", {1}}}, false);
         }},
        {"nan",
         [&](GltfBuilder& b) {
             b.addNode({{"mesh", b.addTriangles({{0, 0, 0}, {std::nanf(""), 0, 0}, {0, 1, 0}}, {})}});
             b.doc["accessors"][0].erase("min");
             b.doc["accessors"][0].erase("max");
         }},
        {"empty", [&](GltfBuilder&) {}},
        {"missingbin", [&](GltfBuilder& b) { base(b); }},
    };
    for (auto& c : cases) {
        GltfBuilder b;
        c.edit(b);
        std::string in = b.write(dir + "/in_" + c.name, "s");
        if (c.name == "missingbin") fs::remove(dir + "/in_" + c.name + "/s.bin");
        fs::create_directories(dir + "/out_" + c.name);
        auto r =
            run(tool("shadowbake") + " " + q(in) + " --sun 0,-1,0 --size 8 -o " + q(dir + "/out_" + c.name + "/o"));
        EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << c.name << ": " << r.err;
        EXPECT_EQ(r.err.rfind("shadowbake: error: " + in + ": ", 0), 0u) << r.err;
        EXPECT_EQ(countFiles(dir + "/out_" + c.name), 0) << c.name;
    }
    // no light anywhere: exit 2 and the message shows the options
    std::string nolight = writeScene(dir + "/nolight", "s", false);
    fs::create_directories(dir + "/out_nolight");
    auto r = run(tool("shadowbake") + " " + q(nolight) + " -o " + q(dir + "/out_nolight/o"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(lineCount(r.err), 1);
    EXPECT_NE(r.err.find("--sun"), std::string::npos);
    EXPECT_NE(r.err.find("--point"), std::string::npos);
    EXPECT_EQ(countFiles(dir + "/out_nolight"), 0);
    // --json-errors: one object per line
    r = run(tool("shadowbake") + " " + q(nolight) + " --json-errors -o " + q(dir + "/out_nolight/o"));
    EXPECT_EQ(r.exit_code, 2);
    json e = json::parse(r.err);
    EXPECT_EQ(e["code"], 2);
    EXPECT_EQ(e["tool"], "shadowbake");
}

// Hostile documents through the tool (docs/shadowbake.md#scene): a wrongly typed property, a
// wrapped index and an out-of-range default scene exit 2 naming the JSON path; --confine DIR
// refuses a buffer outside DIR; --max-pixels bounds the decoded textures.
TEST(ShadowbakeCli, HostileDocumentsExit2NamingTheJsonPath) {
    std::string dir = scratchDir("sbcli_hostile");
    struct Case {
        std::string name;
        std::function<void(GltfBuilder&)> edit;
        std::string needle;
    };
    const std::vector<Case> cases = {
        {"scale",
         [](GltfBuilder& b) {
             b.doc["textures"] = {json::object()};
             b.doc["materials"] = {{{"normalTexture", {{"index", 0}, {"scale", "2"}}}}};
         },
         "materials[0].normalTexture.scale must be a number"},
        {"mesh", [](GltfBuilder& b) { b.doc["nodes"][0]["mesh"] = 4294967296ULL; },
         "nodes[0].mesh: meshes[4294967296] does not exist"},
        {"scene", [](GltfBuilder& b) { b.doc["scene"] = 3; }, "scene: scenes[3] does not exist"},
    };
    for (const Case& c : cases) {
        GltfBuilder b;
        b.addNode({{"mesh", b.addTriangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2})}});
        c.edit(b);
        std::string in = b.write(dir + "/in_" + c.name, "s");
        fs::create_directories(dir + "/out_" + c.name);
        auto r =
            run(tool("shadowbake") + " " + q(in) + " --sun 0,-1,0 --size 8 -o " + q(dir + "/out_" + c.name + "/o"));
        EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << c.name << ": " << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.name << ": " << r.err;
        EXPECT_EQ(countFiles(dir + "/out_" + c.name), 0) << c.name;
    }
    // a buffer one directory up: read by default, refused under --confine
    std::string scene = writeScene(dir + "/tree", "scene");
    json doc = json::parse(std::ifstream(scene));
    doc["buffers"][0]["uri"] = "../scene.bin";
    fs::create_directories(dir + "/tree/sub");
    const std::string up = dir + "/tree/sub/up.gltf";
    std::ofstream(up) << doc.dump();
    auto r = run(tool("shadowbake") + " " + q(up) + " --size 8 -o " + q(dir + "/o_free"));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    r = run(tool("shadowbake") + " " + q(up) + " --confine " + q(dir + "/tree/sub") + " --size 8 -o " +
            q(dir + "/o_confined"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("lies outside"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/o_confined.json"));
    r = run(tool("shadowbake") + " " + q(up) + " --confine " + q(dir + "/tree") + " --size 8 -o " + q(dir + "/o_tree"));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    r = run(tool("shadowbake") + " " + q(up) + " --max-pixels 0 --size 8 -o " + q(dir + "/o_zero"));
    EXPECT_EQ(r.exit_code, 1) << r.err;
}

// An unknown --light: libprobe lists the scene's lights, shadowbake adds its options.
TEST(ShadowbakeCli, UnknownLightHintNamesTheOptions) {
    std::string dir = scratchDir("sbcli_light");
    std::string scene = writeScene(dir + "/in", "scene");
    fs::create_directories(dir + "/out");
    auto r = run(tool("shadowbake") + " " + q(scene) + " --size 8 --light nosuch -o " + q(dir + "/out/o"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("no light is named or numbered 'nosuch' (lights: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("; choose one with --light, or give one with --sun"), std::string::npos) << r.err;
    EXPECT_EQ(countFiles(dir + "/out"), 0);
}

TEST(ShadowbakeCli, UsageAndOutputErrors) {
    std::string dir = scratchDir("sbcli_usage");
    std::string scene = writeScene(dir + "/in", "scene");
    auto r = run(tool("shadowbake") + " " + q(scene) + " -o " + q(dir + "/o") + " --sun 0,-1,0 --point 0,1,0");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(lineCount(r.err), 1);
    r = run(tool("shadowbake") + " " + q(scene) + " -o " + q(dir + "/o") + " --spot 1,2,3");
    EXPECT_EQ(r.exit_code, 1);
    r = run(tool("shadowbake") + " " + q(scene) + " -o " + q(dir + "/o") + " --cascades 2");
    EXPECT_EQ(r.exit_code, 1);
    // output folder missing: exit 4, nothing left behind
    r = run(tool("shadowbake") + " " + q(scene) + " --size 8 -o " + q(dir + "/nope/o"));
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_EQ(lineCount(r.err), 1);
    EXPECT_FALSE(fs::exists(dir + "/nope"));
    EXPECT_EQ(countFiles(dir), 1);  // only the input folder
}

TEST(ShadowbakeCli, DracoSampleFailsNamingTheExtension) {
    std::string draco =
        std::string(PROBE_SHARED_DATA_DIR) + "/gltf/2CylinderEngine-Draco/glTF-Draco/2CylinderEngine.gltf";
    if (!fs::exists(draco)) GTEST_SKIP() << "shared glTF samples absent";
    std::string dir = scratchDir("sbcli_draco");
    auto r = run(tool("shadowbake") + " " + q(draco) + " --sun 0,-1,0 -o " + q(dir + "/o"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(lineCount(r.err), 1);
    EXPECT_NE(r.err.find("KHR_draco_mesh_compression"), std::string::npos) << r.err;
    EXPECT_EQ(countFiles(dir), 0);
}

}  // namespace
