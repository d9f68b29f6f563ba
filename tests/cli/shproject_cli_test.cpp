// SPDX-License-Identifier: Apache-2.0
// shproject end to end: outputs, determinism, error paths and exit codes (docs/shproject.md,
// docs/conventions.md#input-errors-exit-codes-and-limits).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>

#include "cli_runner.h"

namespace probe::test {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

std::string shproject() { return tool("shproject"); }
std::string q(const std::string& s) { return "'" + s + "'"; }

// Writes a float RGB EXR with f(i, j) per pixel.
void writeExr(const std::string& path, int w, int h, const std::function<std::array<float, 3>(int, int)>& f,
              const std::string& probe_layout = "") {
    Imf::Header hdr(w, h);
    for (const char* c : {"R", "G", "B"}) hdr.channels().insert(c, Imf::Channel(Imf::FLOAT));
    if (!probe_layout.empty()) hdr.insert("probe:layout", Imf::StringAttribute(probe_layout));
    std::vector<float> px(size_t(w) * h * 3);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            auto v = f(i, j);
            for (int c = 0; c < 3; ++c) px[(size_t(j) * w + i) * 3 + c] = v[c];
        }
    Imf::OutputFile out(path.c_str(), hdr);
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c)
        fb.insert(names[c],
                  Imf::Slice(Imf::FLOAT, (char*)(px.data() + c), 3 * sizeof(float), size_t(w) * 3 * sizeof(float)));
    out.setFrameBuffer(fb);
    out.writePixels(h);
}

void writeConstant(const std::string& path, int w, int h, float v) {
    writeExr(path, w, h, [&](int, int) { return std::array<float, 3>{v, v, v}; });
}

// Checks the error contract of docs/conventions.md#input-errors-exit-codes-and-limits: exit code, one line on stderr
// naming the file, nothing on stdout, and no file left in the output folder besides the inputs.
void expectCleanFailure(const RunResult& r, int code, const std::string& path, const std::string& dir,
                        int files_before) {
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("shproject: error: "), std::string::npos) << r.err;
    if (!path.empty()) {
        EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
    }
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(countFiles(dir), files_before);
}

TEST(ShprojectCli, FurnaceJsonMatchesTheClosedForm) {
    const std::string d = scratchDir("shp_furnace");
    writeConstant(d + "/f.exr", 64, 32, 1.0f);
    const RunResult r = run(shproject() + " " + q(d + "/f.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["generator"], "shproject 0.2.0");
    EXPECT_EQ(j["input"]["layout"], "latlong");
    EXPECT_EQ(j["input"]["latlongConvention"], "gltf");
    EXPECT_EQ(j["convention"]["order"], 2);
    EXPECT_TRUE(j["convention"]["cutoff"].is_null());
    EXPECT_NEAR(j["radiance"][0][0].get<double>(), 2.0 * std::sqrt(kPi), 1e-12);
    EXPECT_NEAR(j["irradiance"][0][1].get<double>(), 2.0 * kPi * std::sqrt(kPi), 1e-11);
    for (int i = 1; i < 9; ++i) EXPECT_LE(std::abs(j["radiance"][i][2].get<double>()), 1e-12);
    // E(n) = n^T M n = pi for any n: M33 = pi for the furnace (other entries 0).
    EXPECT_NEAR(j["matrices"]["g"][3][3].get<double>(), kPi, 1e-12);
    EXPECT_NEAR(j["stats"]["solid_angle"].get<double>(), 4 * kPi, 1e-12);
    EXPECT_EQ(j["stats"]["nonfinite_pixels"], 0);
}

TEST(ShprojectCli, ByteIdenticalForAnyThreadCount) {
    const std::string d = scratchDir("shp_threads");
    writeExr(d + "/e.exr", 512, 256, [](int i, int j) {
        return std::array<float, 3>{float(1 + (i * 7919 + j * 104729) % 1000 * 1e-3), float(i % 17),
                                    float(j % 13 + 0.5)};
    });
    const RunResult a = run(shproject() + " " + q(d + "/e.exr") + " --order 6 --threads 1");
    const RunResult b = run(shproject() + " " + q(d + "/e.exr") + " --order 6 --threads 2");
    const RunResult c = run(shproject() + " " + q(d + "/e.exr") + " --order 6 --threads 8");
    ASSERT_EQ(a.exit_code, 0) << a.err;
    EXPECT_EQ(a.out, b.out);
    EXPECT_EQ(a.out, c.out);
}

TEST(ShprojectCli, OutputFileAndProfiles) {
    const std::string d = scratchDir("shp_profiles");
    writeExr(d + "/e.exr", 64, 32, [](int i, int j) {
        return std::array<float, 3>{1.0f + i * 0.01f, 0.5f, 0.1f + j * 0.02f};
    });
    RunResult r = run(shproject() + " " + q(d + "/e.exr") + " -o " + q(d + "/e.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.empty());
    const auto j = nlohmann::json::parse(slurp(d + "/e.json"));
    EXPECT_EQ(j["radiance"].size(), 9u);
    for (const char* f : {"threejs", "gltf", "babylon", "unity"}) {
        r = run(shproject() + " " + q(d + "/e.exr") + " --format " + f);
        ASSERT_EQ(r.exit_code, 0) << f << r.err;
        const auto p = nlohmann::json::parse(r.out);
        EXPECT_EQ(p["profile"], f);
        EXPECT_TRUE(p.contains("data"));
        EXPECT_EQ(p["convention"]["workingSpace"], "lin_rec709");
    }
    r = run(shproject() + " " + q(d + "/e.exr") + " --format threejs");
    const auto t = nlohmann::json::parse(r.out);
    ASSERT_EQ(t["data"].size(), 27u);
    // three.js factor 1: data = radiance, coefficient-major.
    EXPECT_EQ(t["data"][3].get<double>(), j["radiance"][1][0].get<double>());
    r = run(shproject() + " " + q(d + "/e.exr") + " --format filament");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(lineCount(r.out), 9);
    r = run(shproject() + " " + q(d + "/e.exr") + " --format glsl");
    EXPECT_NE(r.out.find("probeIrradiance"), std::string::npos);
    r = run(shproject() + " " + q(d + "/e.exr") + " --format hlsl");
    EXPECT_NE(r.out.find("float3 probeIrradiance"), std::string::npos);
    r = run(shproject() + " " + q(d + "/e.exr") + " --format gltf --order 1");
    EXPECT_EQ(r.exit_code, 1);
}

// Writes `text` to `path`.
void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The path of Debian's glslangValidator (glslang-tools), or "" when it is not installed.
std::string glslangValidator() {
    for (const char* p : {"/usr/bin/glslangValidator", "/usr/local/bin/glslangValidator"})
        if (fs::exists(p)) return p;
    return "";
}

// docs/profiles.md#shader-names: two probes with different prefixes compile into one shader with
// the reference GLSL/HLSL front end; the same prefix twice is a redefinition (the control).
TEST(ShprojectCli, ShaderPrefixesLetTwoProbesCompileTogether) {
    const std::string glslang = glslangValidator();
    if (glslang.empty()) GTEST_SKIP() << "glslangValidator (Debian glslang-tools) is not installed";
    const std::string d = scratchDir("shp_prefix");
    writeExr(d + "/a.exr", 32, 16, [](int i, int) { return std::array<float, 3>{0.5f + 0.01f * i, 0.2f, 0.1f}; });
    writeExr(d + "/b.exr", 32, 16, [](int, int j) { return std::array<float, 3>{0.1f, 0.3f + 0.02f * j, 0.4f}; });
    for (const char* lang : {"glsl", "hlsl"}) {
        const std::string flag = std::string("--") + lang + "-prefix";
        std::string a, b, a2;
        RunResult r = run(shproject() + " " + q(d + "/a.exr") + " --format " + lang + " " + flag + " skyA");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        a = r.out;
        r = run(shproject() + " " + q(d + "/b.exr") + " --format " + lang + " " + flag + " skyB");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        b = r.out;
        r = run(shproject() + " " + q(d + "/b.exr") + " --format " + lang + " " + flag + " skyA");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        a2 = r.out;
        EXPECT_NE(a.find("skyAIrradiance("), std::string::npos) << a;
        EXPECT_NE(a.find("skyAMr"), std::string::npos) << a;
        EXPECT_EQ(a.find("probe"), std::string::npos) << a;
        const bool glsl = std::string(lang) == "glsl";
        const std::string main_fn =
            glsl ? "layout(location = 0) out vec4 colour;\n"
                   "void main() { colour = vec4(skyAIrradiance(vec3(0.0, 1.0, 0.0)) + "
                   "skyBIrradiance(vec3(1.0, 0.0, 0.0)), 1.0); }\n"
                 : "float4 main() : SV_Target { return float4(skyAIrradiance(float3(0.0, 1.0, 0.0)) + "
                   "skyBIrradiance(float3(1.0, 0.0, 0.0)), 1.0); }\n";
        const std::string head = glsl ? "#version 450\n" : "";
        const std::string ext = glsl ? ".frag" : ".hlsl";
        const std::string cmd = glslang +
                                (glsl ? " -S frag " : " -D -V -e main -S frag -o " + q(d + "/two.spv") + " ") +
                                q(d + "/two" + ext) + " 2>&1";
        writeText(d + "/two" + ext, head + a + b + main_fn);
        r = run(cmd);
        EXPECT_EQ(r.exit_code, 0) << lang << ": " << r.out;
        // The control: both probes named skyA do not compile.
        writeText(d + "/two" + ext, head + a + a2 + main_fn);
        r = run(cmd);
        EXPECT_NE(r.exit_code, 0) << lang << ": the same prefix twice compiled\n" << r.out;
    }
}

TEST(ShprojectCli, ShaderPrefixErrors) {
    const std::string d = scratchDir("shp_prefix_err");
    writeConstant(d + "/e.exr", 16, 8, 1.0f);
    for (const char* bad : {"'9sky'", "gl_sky", "sky__a", "'sky-a'", "''"}) {
        RunResult r = run(shproject() + " " + q(d + "/e.exr") + " --format glsl --glsl-prefix " + bad);
        EXPECT_EQ(r.exit_code, 1) << bad;
        EXPECT_EQ(lineCount(r.err), 1) << bad << r.err;
        EXPECT_TRUE(r.out.empty()) << bad;
    }
    RunResult r = run(shproject() + " " + q(d + "/e.exr") + " --format json --glsl-prefix sky");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("--format glsl"), std::string::npos) << r.err;
    r = run(shproject() + " " + q(d + "/e.exr") + " --format hlsl --hlsl-prefix _sky2");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("float3 _sky2Irradiance(float3 n)"), std::string::npos) << r.out;
}

// The nine (r, g, b) rows of a Filament sh.txt (cmgen's or --format filament).
std::vector<std::array<double, 3>> filamentRows(const std::string& text) {
    std::vector<std::array<double, 3>> rows;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        std::array<double, 3> v{};
        if (std::sscanf(line.c_str(), " ( %lf , %lf , %lf )", &v[0], &v[1], &v[2]) == 3) rows.push_back(v);
    }
    return rows;
}

// max |E_a - E_b| / max |E_a| of two Filament irradiance SH sets, E evaluated as Filament's shader
// does (sh[0] + sh[1] y + sh[2] z + sh[3] x + ...), on a 72 x 36 grid of normals.
double filamentDifference(const std::vector<std::array<double, 3>>& a, const std::vector<std::array<double, 3>>& b) {
    double worst = 0.0, peak = 0.0;
    for (int i = 0; i < 72; ++i)
        for (int j = 0; j < 36; ++j) {
            const double th = kPi * (j + 0.5) / 36, ph = 2 * kPi * i / 72;
            const double x = std::sin(th) * std::cos(ph), y = std::cos(th), z = std::sin(th) * std::sin(ph);
            const double basis[9] = {1, y, z, x, y * x, y * z, 3 * z * z - 1, z * x, x * x - y * y};
            for (int c = 0; c < 3; ++c) {
                double ea = 0, eb = 0;
                for (int k = 0; k < 9; ++k)
                    ea += a[size_t(k)][size_t(c)] * basis[k], eb += b[size_t(k)][size_t(c)] * basis[k];
                worst = std::max(worst, std::abs(ea - eb));
                peak = std::max(peak, std::abs(ea));
            }
        }
    return worst / peak;
}

// docs/profiles.md#engine-mappings: without --latlong-convention, --format filament reads a
// lat-long as Filament's cmgen does (the openexr convention). The oracle is cmgen itself
// (Debian's libfilament-tools; skipped when it is not installed), its SH of maps with one bright
// spot; the control, the gltf convention given explicitly, must be far off.
TEST(ShprojectCli, FilamentProfileReadsLatLongAsCmgen) {
    const std::string cmgen = "/usr/bin/cmgen";
    if (!fs::exists(cmgen)) GTEST_SKIP() << "cmgen (Debian libfilament-tools) is not installed";
    const std::string d = scratchDir("shp_cmgen");
    double own = 0.0, control = 0.0;
    for (auto [ci, cj] : {std::pair{100, 70}, std::pair{256, 128}, std::pair{400, 20}, std::pair{30, 200}}) {
        writeExr(d + "/spot.exr", 512, 256, [&](int i, int j) {
            const float s = 300.0f * std::exp(-float((i - ci) * (i - ci) + (j - cj) * (j - cj)) / 72.0f);
            const float base = 0.2f + 0.3f * (1.0f - float(j) / 256.0f);
            return std::array<float, 3>{base + s, base + 0.5f * s, base + 0.25f * s};
        });
        RunResult r =
            run(cmgen + " --size=512 --sh=3 --sh-shader --sh-window=no --sh-output=" + q(d + "/cmgen/sh.txt") + " " +
                q(d + "/spot.exr") + " > " + q(d + "/cmgen.log") + " 2>&1");
        ASSERT_EQ(r.exit_code, 0);
        const auto theirs = filamentRows(slurp(d + "/cmgen/sh.txt"));
        ASSERT_EQ(theirs.size(), 9u);
        r = run(shproject() + " " + q(d + "/spot.exr") + " --format filament");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto ours = filamentRows(r.out);
        r = run(shproject() + " " + q(d + "/spot.exr") + " --format filament --latlong-convention gltf");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto gltf = filamentRows(r.out);
        ASSERT_EQ(ours.size(), 9u);
        ASSERT_EQ(gltf.size(), 9u);
        own = std::max(own, filamentDifference(theirs, ours));
        control = std::max(control, filamentDifference(theirs, gltf));
    }
    // What remains is cmgen's resampling of the map into a 512² cube (1.1-1.9 % of max E here,
    // 2.7 % at its default 256²); the same spot read with the other convention is 21-87 % off.
    EXPECT_LE(own, 0.03);
    EXPECT_GE(control, 0.5);
    RecordProperty("cmgen_difference", std::to_string(own));
}

TEST(ShprojectCli, WindowsAndTransformsAreRecorded) {
    const std::string d = scratchDir("shp_window");
    writeExr(d + "/e.exr", 64, 32, [](int i, int j) {
        return std::array<float, 3>{i == 10 && j == 5 ? 5000.0f : 0.1f, 0.1f, 0.1f};
    });
    RunResult r = run(shproject() + " " + q(d + "/e.exr") + " --window auto");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["convention"]["window"], "sinc4");
    EXPECT_GE(j["convention"]["cutoff"].get<double>(), 3.0);
    // cmgen's spelling of the same thing.
    const RunResult cm = run(shproject() + " " + q(d + "/e.exr") + " --window sinc4 --window-cutoff auto");
    ASSERT_EQ(cm.exit_code, 0) << cm.err;
    EXPECT_EQ(cm.out, r.out);
    EXPECT_EQ(run(shproject() + " " + q(d + "/e.exr") + " --window hann --window-cutoff auto").exit_code, 1);
    EXPECT_EQ(run(shproject() + " " + q(d + "/e.exr") + " --window hann --window-cutoff -2").exit_code, 1);
    r = run(shproject() + " " + q(d + "/e.exr") + " --window hann --order 3");
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["convention"]["cutoff"].get<double>(), 4.0);
    EXPECT_EQ(j["radiance"].size(), 16u);
    r = run(shproject() + " " + q(d + "/e.exr") + " --up z --rotate-y 90");
    j = nlohmann::json::parse(r.out);
    // T = Ry(90) * U: U(0,0,1) = (0,1,0); Ry(90)(1,0,0) = (0,0,-1). Row-major 3x3.
    const auto& t = j["convention"]["transform"];
    EXPECT_NEAR(t[1][2].get<double>(), 1.0, 1e-15);   // y_world = z_layout
    EXPECT_NEAR(t[2][0].get<double>(), -1.0, 1e-15);  // z_world = -x_layout
}

TEST(ShprojectCli, SameEnvironmentInLatLongAndCrossSamples) {
    // data_samples: the same analytic sky in both layouts (area-averaged texels). The sun disc
    // covers few texels, so the agreement is set by its rim: a few 1e-3 of L00.
    const std::string s = PROBE_TEST_DATA_DIR;
    const RunResult a = run(shproject() + " " + q(s + "/sky_sun_latlong.exr"));
    const RunResult b = run(shproject() + " " + q(s + "/sky_sun_hcross.exr"));
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_EQ(b.exit_code, 0) << b.err;
    const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
    EXPECT_EQ(jb["input"]["layout"], "hcross");
    const double l00 = ja["radiance"][0][0].get<double>();
    for (int i = 0; i < 9; ++i)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(ja["radiance"][i][c].get<double>(), jb["radiance"][i][c].get<double>(), 1e-2 * l00) << i;
}

TEST(ShprojectCli, ExrChromaticitiesAreConvertedToTheWorkingSpace) {
    // An ACEScg (AP1) file of constant (1, 0, 0): in lin_rec709 it is the first column of the
    // published AP1 -> Rec.709 matrix, (1.70505, -0.13026, -0.02400) (5 digits: tolerance 1e-4).
    const std::string d = scratchDir("shp_chroma");
    {
        Imf::Header hdr(16, 8);
        for (const char* c : {"R", "G", "B"}) hdr.channels().insert(c, Imf::Channel(Imf::FLOAT));
        Imf::addChromaticities(hdr, Imf::Chromaticities(Imath::V2f(0.713f, 0.293f), Imath::V2f(0.165f, 0.830f),
                                                        Imath::V2f(0.128f, 0.044f), Imath::V2f(0.32168f, 0.33767f)));
        std::vector<float> px(16 * 8 * 3, 0.0f);
        for (size_t k = 0; k < px.size(); k += 3) px[k] = 1.0f;
        Imf::OutputFile out((d + "/ap1.exr").c_str(), hdr);
        Imf::FrameBuffer fb;
        const char* names[3] = {"R", "G", "B"};
        for (int c = 0; c < 3; ++c) fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(px.data() + c), 12, 16 * 12));
        out.setFrameBuffer(fb);
        out.writePixels(8);
    }
    RunResult r = run(shproject() + " " + q(d + "/ap1.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["input"]["colorspace"], "ACEScg");
    const double k = 2.0 * std::sqrt(kPi);
    EXPECT_NEAR(j["radiance"][0][0].get<double>() / k, 1.70505, 1e-4);
    EXPECT_NEAR(j["radiance"][0][1].get<double>() / k, -0.13026, 1e-4);
    EXPECT_NEAR(j["radiance"][0][2].get<double>() / k, -0.02400, 1e-4);
    // In the ACEScg working space the values stay as they are.
    r = run(shproject() + " " + q(d + "/ap1.exr") + " --working-space ACEScg");
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["convention"]["workingSpace"], "ACEScg");
    EXPECT_NEAR(j["radiance"][0][0].get<double>() / k, 1.0, 1e-6);
    EXPECT_NEAR(j["radiance"][0][1].get<double>() / k, 0.0, 1e-6);
    // --colorspace overrides the file; an unknown name is a usage error.
    r = run(shproject() + " " + q(d + "/ap1.exr") + " --colorspace lin_rec709");
    EXPECT_NEAR(nlohmann::json::parse(r.out)["radiance"][0][0].get<double>() / k, 1.0, 1e-12);
    EXPECT_EQ(run(shproject() + " " + q(d + "/ap1.exr") + " --colorspace nope").exit_code, 1);
}

TEST(ShprojectCli, FacesInput) {
    const std::string d = scratchDir("shp_faces");
    const char* names[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    for (int f = 0; f < 6; ++f) writeConstant(d + "/env_" + names[f] + ".exr", 8, 8, 1.0f);
    RunResult r = run(shproject() + " --faces " + q(d + "/env_%s.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["input"]["layout"], "faces");
    EXPECT_NEAR(j["radiance"][0][0].get<double>(), 2.0 * std::sqrt(kPi), 1e-12);
    // Comma list, and a face of another size.
    std::string list;
    for (int f = 0; f < 6; ++f) list += (f ? "," : "") + d + "/env_" + names[f] + ".exr";
    r = run(shproject() + " --faces " + q(list));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    writeConstant(d + "/env_pz.exr", 4, 4, 1.0f);
    r = run(shproject() + " --faces " + q(d + "/env_%s.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("env_pz.exr"), std::string::npos) << r.err;
    writeConstant(d + "/env_pz.exr", 8, 4, 1.0f);
    r = run(shproject() + " --faces " + q(d + "/env_%s.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("square"), std::string::npos) << r.err;
    r = run(shproject() + " --faces " + q(d + "/env_%s.exr") + " " + q(d + "/env_px.exr"));
    EXPECT_EQ(r.exit_code, 1);
}

TEST(ShprojectCli, BatchWritesOneFileEachAndReportsEachFailure) {
    const std::string d = scratchDir("shp_batch");
    writeConstant(d + "/a.exr", 16, 8, 1.0f);
    writeConstant(d + "/b.exr", 16, 8, 2.0f);
    { std::ofstream(d + "/c.exr") << "not an image"; }
    RunResult r = run(shproject() + " " + q(d + "/a.exr") + " " + q(d + "/b.exr") + " " + q(d + "/c.exr") +
                      " --out-dir " + q(d + "/out"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("c.exr"), std::string::npos);
    EXPECT_TRUE(fs::exists(d + "/out/a.json"));
    EXPECT_TRUE(fs::exists(d + "/out/b.json"));
    EXPECT_FALSE(fs::exists(d + "/out/c.json"));
    EXPECT_EQ(countFiles(d + "/out"), 2);
    const auto b = nlohmann::json::parse(slurp(d + "/out/b.json"));
    EXPECT_NEAR(b["radiance"][0][0].get<double>(), 4.0 * std::sqrt(kPi), 1e-12);
    // Two inputs with the same stem collide: a usage error before anything runs.
    fs::create_directories(d + "/sub");
    writeConstant(d + "/sub/a.exr", 16, 8, 1.0f);
    r = run(shproject() + " " + q(d + "/a.exr") + " " + q(d + "/sub/a.exr") + " --out-dir " + q(d + "/out2"));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_FALSE(fs::exists(d + "/out2"));
    r = run(shproject() + " " + q(d + "/a.exr") + " " + q(d + "/b.exr"));
    EXPECT_EQ(r.exit_code, 1);
}

TEST(ShprojectCli, BadInputsExit2WithOneLineAndNoOutput) {
    const std::string d = scratchDir("shp_bad");
    { std::ofstream(d + "/empty.exr"); }
    { std::ofstream(d + "/text.exr") << "this is a text file, not an EXR\n"; }
    writeConstant(d + "/good.exr", 64, 32, 1.0f);
    {
        const std::string good = slurp(d + "/good.exr");
        std::ofstream(d + "/truncated.exr", std::ios::binary) << good.substr(0, good.size() / 2);
    }
    writeConstant(d + "/wide.exr", 30, 10, 1.0f);
    writeConstant(d + "/square.exr", 16, 16, 1.0f);
    writeExr(d + "/nan.exr", 16, 8, [](int i, int j) {
        return std::array<float, 3>{i == 3 && j == 2 ? std::nanf("") : 1.0f, i == 5 && j == 6 ? INFINITY : 1.0f, 1.0f};
    });
    {
        // A header that declares 10^6 x 10^6 pixels (its pixel data is never written).
        Imf::Header hdr(1000000, 1000000);
        for (const char* c : {"R", "G", "B"}) hdr.channels().insert(c, Imf::Channel(Imf::HALF));
        hdr.compression() = Imf::ZIP_COMPRESSION;
        try {
            Imf::OutputFile out((d + "/huge.exr").c_str(), hdr);
        } catch (...) {
        }
    }
    const int files = countFiles(d);
    struct Case {
        std::string file, extra, expect;
    };
    for (const Case& c : {Case{"empty.exr", "", "empty"}, Case{"text.exr", "", ""}, Case{"truncated.exr", "", ""},
                          Case{"wide.exr", "", "--layout"}, Case{"square.exr", "", "--layout"},
                          Case{"huge.exr", "", "pixels"}, Case{"nan.exr", "", "NaN"}, Case{"missing.exr", "", ""}}) {
        const std::string out = d + "/out.json";
        const RunResult r = run(shproject() + " " + q(d + "/" + c.file) + " -o " + q(out) + c.extra);
        SCOPED_TRACE(c.file);
        expectCleanFailure(r, 2, c.file, d, files);
        if (!c.expect.empty()) {
            EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
        }
    }
    // The NaN policy options accept the file.
    EXPECT_EQ(run(shproject() + " " + q(d + "/nan.exr") + " --nonfinite zero").exit_code, 0);
    const RunResult cl = run(shproject() + " " + q(d + "/nan.exr") + " --nonfinite clamp --clamp 10");
    ASSERT_EQ(cl.exit_code, 0) << cl.err;
    EXPECT_EQ(nlohmann::json::parse(cl.out)["stats"]["nonfinite_pixels"], 2);
    // --layout makes the square image valid.
    EXPECT_EQ(run(shproject() + " " + q(d + "/square.exr") + " --layout angular").exit_code, 0);
    // --max-pixels refuses before reading.
    const RunResult mp = run(shproject() + " " + q(d + "/good.exr") + " --max-pixels 100");
    EXPECT_EQ(mp.exit_code, 2);
    // --json-errors: one JSON object per line.
    const RunResult je = run(shproject() + " " + q(d + "/text.exr") + " --json-errors");
    EXPECT_EQ(je.exit_code, 2);
    const auto e = nlohmann::json::parse(je.err);
    EXPECT_EQ(e["tool"], "shproject");
    EXPECT_EQ(e["code"], 2);
    EXPECT_NE(e["path"].get<std::string>().find("text.exr"), std::string::npos);
}

TEST(ShprojectCli, UsageAndOutputErrors) {
    const std::string d = scratchDir("shp_usage");
    writeConstant(d + "/good.exr", 64, 32, 1.0f);
    const std::string good = q(d + "/good.exr");
    for (const std::string& args : std::vector<std::string>{
             "", "--no-such-option x.exr", "--order 9 " + q(d + "/good.exr"), "--window banana " + q(d + "/good.exr"),
             "--format nope " + q(d + "/good.exr"), "--layout foo " + q(d + "/good.exr"),
             "--rotate 1,2 " + q(d + "/good.exr"), "--up x " + q(d + "/good.exr")}) {
        const RunResult r = run(shproject() + " " + args);
        EXPECT_EQ(r.exit_code, 1) << args << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << args << ": " << r.err;
    }
    // Output that cannot be written: a path below a regular file.
    { std::ofstream(d + "/file"); }
    const RunResult r = run(shproject() + " " + q(d + "/good.exr") + " -o " + q(d + "/file/out.json"));
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_EQ(lineCount(r.err), 1);
    EXPECT_EQ(run(shproject() + " --help").exit_code, 0);
}

// Independent oracle for a real map: each texel's exact cell integral of the 9 basis
// polynomials (written out here) by a 6x6 Gauss-Legendre product rule in (theta, phi).
TEST(ShprojectCli, RealMapGraceLatLongAgainstIndependentProjection) {
    const std::string path =
        std::string(PROBE_SHARED_DATA_DIR) + "/envmaps/debevec-grace-latlong-pbrtv2/grace_latlong.exr";
    if (!fs::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
    const RunResult r = run(shproject() + " " + q(path));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    Imf::InputFile in(path.c_str());
    const Imath::Box2i dw = in.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    std::vector<float> px(size_t(w) * h * 3);
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    char* base = (char*)px.data() - (size_t(dw.min.y) * w + dw.min.x) * 3 * sizeof(float);
    for (int c = 0; c < 3; ++c)
        fb.insert(names[c],
                  Imf::Slice(Imf::FLOAT, base + c * sizeof(float), 3 * sizeof(float), size_t(w) * 3 * sizeof(float)));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    // 6-point Gauss-Legendre nodes on [-1, 1].
    const double gx[6] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                          0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
    const double gw[6] = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                          0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
    auto basis = [](double x, double y, double z, double* o) {
        const double c0 = 0.5 / std::sqrt(kPi), c1 = std::sqrt(3 / (4 * kPi)), c2 = 0.5 * std::sqrt(15 / kPi);
        const double c3 = 0.25 * std::sqrt(5 / kPi), c4 = 0.25 * std::sqrt(15 / kPi);
        o[0] = c0, o[1] = c1 * y, o[2] = c1 * z, o[3] = c1 * x, o[4] = c2 * x * y, o[5] = c2 * y * z;
        o[6] = c3 * (3 * z * z - 1), o[7] = c2 * x * z, o[8] = c4 * (x * x - y * y);
    };
    std::vector<double> L(27, 0.0);
    for (int jj = 0; jj < h; ++jj) {
        // The 6x6 weights of this row's cells: w(theta) w(phi) sin(theta) times the basis, per column.
        for (int ii = 0; ii < w; ++ii) {
            double cell[9] = {0};
            for (int a = 0; a < 6; ++a) {
                const double th = kPi * (jj + 0.5 + 0.5 * gx[a]) / h;
                for (int b = 0; b < 6; ++b) {
                    const double ph = 2 * kPi * ((ii + 0.5 + 0.5 * gx[b]) / w - 0.5);
                    const double wt = gw[a] * gw[b] * 0.25 * (kPi / h) * (2 * kPi / w) * std::sin(th);
                    double y[9];
                    basis(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph), y);
                    for (int k = 0; k < 9; ++k) cell[k] += wt * y[k];
                }
            }
            for (int k = 0; k < 9; ++k)
                for (int c = 0; c < 3; ++c) L[k * 3 + c] += cell[k] * px[(size_t(jj) * w + ii) * 3 + c];
        }
    }
    // Both are exact cell integrals of the same piecewise-constant image (the oracle's 6x6 rule
    // is exact to ~1e-13 per cell): they agree to accumulated rounding.
    for (int k = 0; k < 9; ++k)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(j["radiance"][k][c].get<double>(), L[k * 3 + c], 1e-9 * std::abs(L[c])) << k << " " << c;
}

}  // namespace
}  // namespace probe::test
