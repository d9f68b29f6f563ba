// SPDX-License-Identifier: Apache-2.0
// The `irradiance` CLI: outputs and attributes, methods, pipes from shproject, the round trip,
// determinism across --threads, --compare/--report, and the error paths of
// docs/conventions.md#input-errors-exit-codes-and-limits.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <ImfChannelList.h>
#include <ImfEnvmapAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>

#include <nlohmann/json.hpp>

#include <probe/image_io.h>
#include <probe/sh.h>

#include "cli_runner.h"

namespace {

namespace fs = std::filesystem;
using probe::test::run;
using probe::test::scratchDir;
using probe::test::slurp;
using probe::test::tool;

constexpr double kPi = std::numbers::pi;
constexpr double kFloatStorage = 1.2e-7;  // float32 output: half an ulp is 6e-8 relative

struct ExrRead {
    int width = 0, height = 0;
    std::vector<float> r, g, b;
    std::map<std::string, std::string> strings;
    bool has_envmap = false;
    int envmap = -1;
};

// Reads an EXR with OpenEXR directly (independent of libprobe's reader).
ExrRead readExr(const std::string& path) {
    ExrRead e;
    Imf::InputFile f(path.c_str());
    const Imath::Box2i dw = f.header().dataWindow();
    e.width = dw.max.x - dw.min.x + 1;
    e.height = dw.max.y - dw.min.y + 1;
    for (auto it = f.header().begin(); it != f.header().end(); ++it)
        if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
            e.strings[it.name()] = s->value();
    e.has_envmap = Imf::hasEnvmap(f.header());
    if (e.has_envmap) e.envmap = int(Imf::envmap(f.header()));
    const size_t n = size_t(e.width) * e.height;
    e.r.resize(n);
    e.g.resize(n);
    e.b.resize(n);
    Imf::FrameBuffer fb;
    auto slice = [&](std::vector<float>& v) {
        return Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data() - dw.min.x - size_t(dw.min.y) * e.width),
                          sizeof(float), sizeof(float) * e.width);
    };
    fb.insert("R", slice(e.r));
    fb.insert("G", slice(e.g));
    fb.insert("B", slice(e.b));
    f.setFrameBuffer(fb);
    f.readPixels(dw.min.y, dw.max.y);
    return e;
}

void writeEnv(const std::string& path, int w, int h, const std::function<void(int, int, float*)>& pixel,
              std::map<std::string, std::string> attrs = {}) {
    probe::ExrImage img;
    img.width = w;
    img.height = h;
    img.channel_names = {"R", "G", "B"};
    img.data.assign(3, std::vector<float>(size_t(w) * h));
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            float p[3];
            pixel(i, j, p);
            for (int c = 0; c < 3; ++c) img.data[c][size_t(j) * w + i] = p[c];
        }
    img.string_attributes = std::move(attrs);
    ASSERT_TRUE(probe::writeExrAtomic(path, img));
}

void writeWhite(const std::string& path, int w, int h) {
    writeEnv(path, w, h, [](int, int, float* p) { p[0] = p[1] = p[2] = 1.0f; });
}

// A smooth, coloured sky with a bright spot (not band-limited, so SH and exact differ).
void writeSky(const std::string& path, int w, int h) {
    writeEnv(path, w, h, [&](int i, int j, float* p) {
        const double t = kPi * (j + 0.5) / h, ph = 2 * kPi * ((i + 0.5) / w - 0.5);
        const double sun = std::exp(-((t - 0.6) * (t - 0.6) + (ph - 0.8) * (ph - 0.8)) * 40.0);
        p[0] = float(0.5 + 0.4 * std::cos(t) + 20.0 * sun);
        p[1] = float(0.6 + 0.3 * std::cos(t) * std::sin(ph) + 18.0 * sun);
        p[2] = float(0.9 + 0.2 * std::sin(t) + 10.0 * sun);
    });
}

std::string q(const std::string& s) { return "'" + s + "'"; }

class IrradianceCli : public ::testing::Test {
protected:
    void SetUp() override {
        dir = scratchDir(std::string("irradiance_cli_") +
                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
        irr = tool("irradiance");
        shp = tool("shproject");
    }
    std::string dir, irr, shp;
};

TEST_F(IrradianceCli, WhiteFurnaceShAndExact) {
    const std::string in = dir + "/white.exr";
    writeWhite(in, 128, 64);
    for (const char* method : {"sh", "exact"}) {
        const std::string out = dir + "/out_" + method + ".exr";
        auto r = run(irr + " " + q(in) + " -o " + q(out) + " --method " + method + " --size 32x16");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_TRUE(r.out.empty());  // stdout carries only data
        ExrRead e = readExr(out);
        ASSERT_EQ(e.width, 32);
        ASSERT_EQ(e.height, 16);
        // sh: exact to float storage; exact: the quadrature error of the texels crossed by the
        // terminator, which underestimate (convexity of max(0, .)) by about h^2/6 relative in
        // total, h = pi/H the texel size (docs/irradiance.md; measured 0.07 h^2 = 1.7e-4 here)
        const double h = kPi / 64;
        const double tol = std::string(method) == "sh" ? kFloatStorage : h * h / 6;
        for (size_t k = 0; k < e.r.size(); ++k) {
            ASSERT_NEAR(e.r[k], kPi, tol * kPi);
            ASSERT_NEAR(e.b[k], kPi, tol * kPi);
        }
        EXPECT_EQ(e.strings["probe:layout"], "latlong");
        EXPECT_EQ(e.strings["probe:latlongConvention"], "gltf");
        EXPECT_EQ(e.strings["irradianceNormalization"], "E");
        EXPECT_FALSE(e.has_envmap);  // gltf lat-long pixels do not follow ImfEnvmap
    }
    const std::string out = dir + "/pi.exr";
    auto r = run(irr + " " + q(in) + " -o " + q(out) + " --normalize E/pi --size 16x8");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ExrRead e = readExr(out);
    EXPECT_EQ(e.strings["irradianceNormalization"], "E/pi");
    for (float v : e.g) ASSERT_NEAR(v, 1.0, kFloatStorage);
}

TEST_F(IrradianceCli, OutputLayoutsAndEnvmapAttribute) {
    const std::string in = dir + "/white.exr";
    writeWhite(in, 64, 32);
    struct Case {
        std::string args;
        int w, h;
        std::string layout;
        int envmap;
    };
    for (const Case& c :
         {Case{"--layout latlong --latlong-convention openexr --size 64x32", 64, 32, "latlong", 0},
          Case{"--layout hcross --face 8", 32, 24, "hcross", -1},
          Case{"--layout vcross --face 8", 24, 32, "vcross", -1}, Case{"--layout hstrip --face 4", 24, 4, "hstrip", -1},
          Case{"--layout vstrip --face 4", 4, 24, "vstrip", -1},
          Case{"--layout exrcube --face 8", 8, 48, "exrcube", 1}}) {
        const std::string out = dir + "/o_" + c.layout + ".exr";
        auto r = run(irr + " " + q(in) + " -o " + q(out) + " " + c.args);
        ASSERT_EQ(r.exit_code, 0) << c.args << ": " << r.err;
        ExrRead e = readExr(out);
        EXPECT_EQ(e.width, c.w) << c.args;
        EXPECT_EQ(e.height, c.h) << c.args;
        EXPECT_EQ(e.strings["probe:layout"], c.layout);
        EXPECT_EQ(e.envmap, c.envmap) << c.args;
        float mx = 0.0f;
        for (float v : e.r) mx = std::max(mx, v);
        EXPECT_NEAR(mx, kPi, kFloatStorage * kPi) << c.args;
    }
    auto r = run(irr + " " + q(in) + " -o " + q(dir + "/f_%s.exr") + " --layout faces --face 4");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"px", "nx", "py", "ny", "pz", "nz"})
        EXPECT_TRUE(fs::exists(dir + "/f_" + std::string(f) + ".exr")) << f;
}

TEST_F(IrradianceCli, ShFromStdinJson) {
    // hand-written coefficients: L00 = 2 sqrt(pi) is a white furnace, so E = pi everywhere
    const std::string out = dir + "/o.exr";
    const double l00 = 2.0 * std::sqrt(kPi);
    nlohmann::json j;
    j["radiance"] = nlohmann::json::array();
    for (int i = 0; i < 9; ++i)
        j["radiance"].push_back(i == 0 ? nlohmann::json{l00, l00, l00} : nlohmann::json{0, 0, 0});
    j["convention"] = {{"order", 2}, {"window", "none"}};
    auto r = run(irr + " --sh - -o " + q(out) + " --size 16x8", j.dump());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ExrRead e = readExr(out);
    for (float v : e.r) ASSERT_NEAR(v, kPi, kFloatStorage * kPi);
}

TEST_F(IrradianceCli, PipeFromShproject) {
    const std::string in = dir + "/sky.exr";
    writeSky(in, 128, 64);
    const std::string piped = dir + "/piped.exr", direct = dir + "/direct.exr";
    auto r = run(shp + " " + q(in) + " | " + irr + " --sh - -o " + q(piped));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run(irr + " " + q(in) + " -o " + q(direct));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ExrRead a = readExr(piped), b = readExr(direct);
    ASSERT_EQ(a.r.size(), b.r.size());
    // the JSON carries doubles at round-trip precision: the maps agree to float storage
    for (size_t k = 0; k < a.r.size(); ++k) ASSERT_NEAR(a.g[k], b.g[k], kFloatStorage * std::abs(b.g[k]) + 1e-7);
}

TEST_F(IrradianceCli, RoundTripThroughShproject) {
    // E/pi irradiance lat-long -> shproject --order 2 --window none: its radiance equals the
    // original irradiance coefficients / pi. Error budget: float storage plus the midpoint-rule
    // quadrature of the map's texel-centre samples against shproject's exact cell integrals,
    // bounded by h^2/4 relative to max (h = pi/H, H = 128 here).
    const std::string in = dir + "/sky.exr", irrmap = dir + "/irr.exr";
    writeSky(in, 256, 128);
    auto r0 = run(shp + " " + q(in) + " --order 2 --window none");
    ASSERT_EQ(r0.exit_code, 0) << r0.err;
    nlohmann::json orig = nlohmann::json::parse(r0.out);
    auto r1 = run(irr + " " + q(in) + " -o " + q(irrmap) + " --normalize E/pi --size 256x128");
    ASSERT_EQ(r1.exit_code, 0) << r1.err;
    auto r2 = run(shp + " " + q(irrmap) + " --order 2 --window none");
    ASSERT_EQ(r2.exit_code, 0) << r2.err;
    nlohmann::json back = nlohmann::json::parse(r2.out);
    const double h = kPi / 128;
    const double kTol = h * h / 4 + 1e-6;
    double max_e = 0.0, max_d = 0.0;
    for (int i = 0; i < 9; ++i)
        for (int c = 0; c < 3; ++c) {
            const double e = orig["irradiance"][i][c].get<double>() / kPi;
            max_e = std::max(max_e, std::abs(e));
            max_d = std::max(max_d, std::abs(back["radiance"][i][c].get<double>() - e));
        }
    EXPECT_LT(max_d / max_e, kTol);
}

TEST_F(IrradianceCli, ByteIdenticalForAnyThreadCount) {
    const std::string in = dir + "/sky.exr";
    writeSky(in, 128, 64);
    for (const char* method : {"sh", "exact"}) {
        std::string first;
        for (int t : {1, 2, 3}) {
            const std::string out = dir + "/t" + std::to_string(t) + method + ".exr";
            auto r =
                run(irr + " " + q(in) + " -o " + q(out) + " --method " + method + " --threads " + std::to_string(t));
            ASSERT_EQ(r.exit_code, 0) << r.err;
            if (first.empty())
                first = slurp(out);
            else
                EXPECT_EQ(slurp(out), first) << method << " threads " << t;
        }
    }
}

TEST_F(IrradianceCli, CompareTableAndReport) {
    const std::string in = dir + "/sky.exr", rep = dir + "/rep.json";
    writeSky(in, 128, 64);
    auto r = run(irr + " " + q(in) + " --compare --report " + q(rep) + " --size 64x32");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(probe::test::lineCount(r.out), 5) << r.out;  // header + R G B Y
    EXPECT_NE(r.out.find("max_rel"), std::string::npos);
    nlohmann::json j = nlohmann::json::parse(slurp(rep));
    const double l2 = j["errors"]["luminance"]["rel_l2"].get<double>();
    // the sky with a sun is not band-limited: order-2 SH differs from the exact map, but by
    // percent, not by orders of magnitude
    EXPECT_GT(l2, 1e-4);
    EXPECT_LT(l2, 0.2);
    EXPECT_EQ(j["b"]["method"], "exact");

    // two existing maps: a map against itself is exact
    const std::string a = dir + "/a.exr", b = dir + "/b.exr";
    ASSERT_EQ(run(irr + " " + q(in) + " -o " + q(a) + " --size 32x16").exit_code, 0);
    ASSERT_EQ(run(irr + " " + q(in) + " -o " + q(b) + " --size 32x16 --method exact").exit_code, 0);
    r = run(irr + " --compare " + q(a) + " " + q(a) + " --report " + q(rep));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    j = nlohmann::json::parse(slurp(rep));
    EXPECT_EQ(j["errors"]["r"]["max_rel"].get<double>(), 0.0);
    r = run(irr + " --compare " + q(a) + " " + q(b) + " --report " + q(rep));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    j = nlohmann::json::parse(slurp(rep));
    EXPECT_GT(j["errors"]["g"]["max_rel"].get<double>(), 0.0);
}

// The hints name irradiance's own options (docs/irradiance.md#errors-and-exit-codes).
TEST_F(IrradianceCli, HintsNameItsOwnOptions) {
    const std::string out = dir + "/o.exr";
    writeWhite(dir + "/square.exr", 16, 16);
    auto r = run(irr + " " + q(dir + "/square.exr") + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("square image is ambiguous (angular or mirror ball): pass --input-layout angular or "
                         "--input-layout mirrorball"),
              std::string::npos)
        << r.err;
    writeWhite(dir + "/wide.exr", 30, 10);
    r = run(irr + " " + q(dir + "/wide.exr") + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("; pass --input-layout"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find(" --layout"), std::string::npos) << r.err;
    // An EXR without RGB: refused, without a --channels hint (irradiance has no such option).
    {
        probe::ExrImage z;
        z.width = 32;
        z.height = 16;
        z.channel_names = {"Z"};
        z.data.assign(1, std::vector<float>(32 * 16, 1.0f));
        ASSERT_TRUE(probe::writeExrAtomic(dir + "/z.exr", z));
    }
    r = run(irr + " " + q(dir + "/z.exr") + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("no R,G,B or Y channels"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("--channels"), std::string::npos) << r.err;
    // NaN pixels with the SH method: irradiance's --nonfinite has no clamp.
    writeEnv(dir + "/nan.exr", 32, 16,
             [](int i, int j, float* p) { p[0] = p[1] = p[2] = (i == 5 && j == 3) ? std::nanf("") : 1.0f; });
    r = run(irr + " " + q(dir + "/nan.exr") + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("use --nonfinite zero to accept them"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("clamp"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

// --method exact refuses, before allocating, an input whose exact convolution needs more memory
// than the machine has (docs/irradiance.md#memory): a header that declares 10^6 x 5 10^5 pixels.
TEST_F(IrradianceCli, ExactRefusesWhatDoesNotFitInMemory) {
    const std::string in = dir + "/huge.exr", out = dir + "/o.exr";
    {
        Imf::Header hdr(1000000, 500000);
        for (const char* c : {"R", "G", "B"}) hdr.channels().insert(c, Imf::Channel(Imf::HALF));
        hdr.compression() = Imf::ZIP_COMPRESSION;
        try {
            Imf::OutputFile o(in.c_str(), hdr);  // its pixels are never written
        } catch (...) {
        }
    }
    auto r = run(irr + " " + q(in) + " -o " + q(out) + " --method exact --max-pixels 1000000000000");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(probe::test::lineCount(r.err), 1) << r.err;
    // 5e11 texels x 68 bytes + 8192 x 100 bytes
    EXPECT_NE(r.err.find("the exact method needs about 31665.0 GiB for a 1000000x500000 input"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("--prefilter"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

// docs/irradiance.md#one-direction-at-a-time: --at gives, at a texel centre's direction, the
// value the map has at that texel, for the sh method (from the map, from an --sh document with a
// sun) and the exact method; and the SH radiance with --radiance.
TEST_F(IrradianceCli, AtDirectionsEqualTheMap) {
    const std::string in = dir + "/sky.exr", doc = dir + "/sun.json";
    writeSky(in, 128, 64);
    const std::string sky_sun = std::string(PROBE_TEST_DATA_DIR) + "/sky_sun_latlong.exr";
    ASSERT_EQ(run(shp + " " + q(sky_sun) + " --extract-sun -o " + q(doc)).exit_code, 0);
    ASSERT_TRUE(nlohmann::json::parse(slurp(doc))["sun"].is_object());
    const int w = 16, h = 8;
    struct Case {
        std::string name, source, args;
    };
    for (const Case& c : {Case{"sh", q(in), ""}, Case{"sh-sun", "--sh " + q(doc), ""},
                          Case{"exact", q(in), " --method exact"}, Case{"e-over-pi", q(in), " --normalize E/pi"}}) {
        const std::string map = dir + "/" + c.name + ".exr";
        auto r = run(irr + " " + c.source + c.args + " --size 16x8 -o " + q(map));
        ASSERT_EQ(r.exit_code, 0) << c.name << r.err;
        const ExrRead e = readExr(map);
        // texel centres of the gltf lat-long (docs/conventions.md#environment-map-layouts)
        std::string at;
        std::vector<std::pair<int, int>> texels = {{0, 0}, {3, 2}, {8, 4}, {12, 6}, {15, 7}, {5, 3}};
        for (auto [i, j] : texels) {
            const double t = kPi * (j + 0.5) / h, ph = 2 * kPi * ((i + 0.5) / w - 0.5);
            char buf[128];
            std::snprintf(buf, sizeof buf, " --at %.17g,%.17g,%.17g", std::sin(t) * std::cos(ph), std::cos(t),
                          std::sin(t) * std::sin(ph));
            at += buf;
        }
        r = run(irr + " " + c.source + c.args + at);
        ASSERT_EQ(r.exit_code, 0) << c.name << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["method"], c.name == "exact" ? "exact" : "sh");
        if (c.name == "sh-sun") {
            EXPECT_EQ(j["sun"], true);
        }
        ASSERT_EQ(j["directions"].size(), texels.size());
        for (size_t k = 0; k < texels.size(); ++k) {
            const size_t px = size_t(texels[k].second) * w + size_t(texels[k].first);
            const float map_v[3] = {e.r[px], e.g[px], e.b[px]};
            for (int ch = 0; ch < 3; ++ch) {
                const double v = j["directions"][k]["irradiance"][ch].get<double>();
                EXPECT_NEAR(v, map_v[ch], 2 * kFloatStorage * std::abs(v)) << c.name << " texel " << k << " ch " << ch;
            }
        }
    }
    // The white furnace: E = pi and the SH radiance 1 in every direction.
    writeWhite(dir + "/white.exr", 64, 32);
    auto r = run(irr + " " + q(dir + "/white.exr") + " --at 0,0,1 --at -3,4,12 --radiance -o " + q(dir + "/at.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.empty());
    const auto j = nlohmann::json::parse(slurp(dir + "/at.json"));
    ASSERT_EQ(j["directions"].size(), 2u);
    EXPECT_NEAR(j["directions"][1]["at"][0].get<double>(), -3.0 / 13.0, 1e-15);
    for (int k = 0; k < 2; ++k)
        for (int ch = 0; ch < 3; ++ch) {
            EXPECT_NEAR(j["directions"][k]["irradiance"][ch].get<double>(), kPi, 1e-12);
            EXPECT_NEAR(j["directions"][k]["radiance"][ch].get<double>(), 1.0, 1e-12);
        }
}

TEST_F(IrradianceCli, AtErrors) {
    writeWhite(dir + "/white.exr", 64, 32);
    const std::string in = q(dir + "/white.exr");
    for (const std::string bad :
         {"--at 1,2", "--at 0,0,0", "--at 1,2,x", "--at 1,2,3,4", "--at nan,0,1", "--at 1,0,0 --compare",
          "--at 1,0,0 --radiance --method exact", "--radiance -o x.exr"}) {
        auto r = run(irr + " " + in + " " + bad);
        EXPECT_EQ(r.exit_code, 1) << bad;
        EXPECT_EQ(probe::test::lineCount(r.err), 1) << bad << r.err;
        EXPECT_TRUE(r.out.empty()) << bad;
    }
    EXPECT_EQ(probe::test::countFiles(dir), 1);
}

TEST_F(IrradianceCli, BadInputs) {
    const std::string in = dir + "/white.exr", out = dir + "/o.exr";
    writeWhite(in, 32, 16);
    struct Case {
        std::string cmd, stdin_text;
        int code;
        std::string needle;
    };
    const std::string nine = "[[1,1,1],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]";
    const std::string eight = "[[1,1,1],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]";
    const std::vector<Case> cases = {
        {irr + " " + q(dir + "/missing.exr") + " -o " + q(out), "", 2, "missing.exr"},
        {irr + " --sh - -o " + q(out), "{\"radiance\": [[1,2,3],", 2, "malformed JSON"},
        {irr + " --sh - -o " + q(out), "{\"radiance\": " + eight + "}", 2, "8 coefficients"},
        {irr + " --sh - -o " + q(out), "{\"radiance\": [[NaN,1,1]" + nine.substr(8) + "}", 2, "NaN"},
        {irr + " --sh - -o " + q(out), "{\"radiance\": [[null,1,1]" + nine.substr(8) + "}", 2, "null"},
        {irr + " --sh - -o " + q(out), "{\"coefficients\": []}", 2, "radiance"},
        {irr + " --sh - -o " + q(out), "{\"radiance\": " + nine + ", \"convention\": {\"order\": 3}}", 2, "order"},
        {irr + " --sh - -o " + q(out) + " --order 3", "{\"radiance\": " + nine + "}", 1, "--order"},
        {irr + " " + q(in), "", 1, "-o"},
        {irr + " " + q(in) + " -o " + q(out) + " --face 8", "", 1, "--face"},
        {irr + " " + q(in) + " -o " + q(out) + " --layout hcross --size 30x20", "", 1, "size"},
        {irr + " " + q(in) + " -o " + q(out) + " --layout nonsense", "", 1, "--layout"},
        {irr + " " + q(in) + " -o " + q(out) + " --method exact --sh -", "{}", 1, "--sh"},
        {irr + " " + q(in) + " -o " + q(out) + " --prefilter 4", "", 1, "--prefilter"},
        {irr + " " + q(in) + " -o " + q(out) + " --bogus", "", 1, "bogus"},
        {irr + " " + q(in) + " -o " + q(dir + "/no/such/dir/o.exr"), "", 4, "o.exr"},
    };
    for (const Case& c : cases) {
        auto r = run(c.cmd, c.stdin_text);
        EXPECT_EQ(r.exit_code, c.code) << c.cmd << "\n" << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.cmd << "\n" << r.err;
        EXPECT_EQ(probe::test::lineCount(r.err), 1) << c.cmd << "\n" << r.err;  // one line
        EXPECT_EQ(r.err.rfind("irradiance: error: ", 0), 0u) << r.err;
        EXPECT_TRUE(r.out.empty());
    }
    EXPECT_FALSE(fs::exists(out));               // never a partial output
    EXPECT_EQ(probe::test::countFiles(dir), 1);  // no temporaries left beside the targets

    // NaN pixel in the input: exit 2 with the count and the first position, both methods
    const std::string nan_in = dir + "/nan.exr";
    writeEnv(nan_in, 32, 16,
             [](int i, int j, float* p) { p[0] = p[1] = p[2] = (i == 5 && j == 3) ? std::nanf("") : 1.0f; });
    for (const char* method : {"sh", "exact"}) {
        auto r = run(irr + " " + q(nan_in) + " -o " + q(out) + " --method " + method);
        EXPECT_EQ(r.exit_code, 2) << method << r.err;
        EXPECT_NE(r.err.find("nan.exr"), std::string::npos) << r.err;
    }
    auto r = run(irr + " " + q(nan_in) + " -o " + q(out) + " --method exact --nonfinite zero");
    EXPECT_EQ(r.exit_code, 0) << r.err;

    // --json-errors: one JSON object per line
    r = run(irr + " --sh - -o " + q(out) + " --json-errors", "{\"radiance\": " + eight + "}");
    EXPECT_EQ(r.exit_code, 2);
    nlohmann::json j = nlohmann::json::parse(r.err);
    EXPECT_EQ(j["tool"], "irradiance");
    EXPECT_EQ(j["code"], 2);
    EXPECT_EQ(j["path"], "-");
}

}  // namespace
