// SPDX-License-Identifier: Apache-2.0
// The `probeview` CLI: option checks, the exit codes of docs/conventions.md#input-errors-exit-codes-and-limits and
// one-line errors, no partial outputs, and that each mode writes what it promises. Skipped when probeview is not built
// (no OSMesa).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace {

namespace fs = std::filesystem;
using probe::test::countFiles;
using probe::test::lineCount;
using probe::test::run;
using probe::test::scratchDir;
using probe::test::tool;

#define REQUIRE_PROBEVIEW()                                                                    \
    do {                                                                                       \
        if (!fs::exists(tool("probeview"))) GTEST_SKIP() << "probeview not built (no OSMesa)"; \
    } while (0)

std::string pv() { return "LP_NUM_THREADS=2 '" + tool("probeview") + "'"; }
std::string sample(const std::string& f) { return std::string(PROBE_TEST_DATA_DIR) + "/" + f; }

// A minimal valid SH JSON: constant irradiance pi (white furnace), matrices only.
std::string furnaceJson(const std::string& dir) {
    std::string p = dir + "/furnace.json";
    std::ofstream f(p);
    f << R"({"matrices": {"r": [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,3.141592653589793]],
                          "g": [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,3.141592653589793]],
                          "b": [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,3.141592653589793]]}})";
    return p;
}

void expectOneLineError(const probe::test::RunResult& r, int code, const std::string& needle) {
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("probeview: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
}

// Every tool answers --version with "TOOL VERSION", the version of libprobe it links.
TEST(ProbeviewCli, EveryToolAnswersVersion) {
    for (const char* t : {"shproject", "irradiance", "shadowbake", "probeview"}) {
        if (!fs::exists(tool(t))) continue;  // probeview without OSMesa
        auto r = run("'" + tool(t) + "' --version");
        EXPECT_EQ(r.exit_code, 0) << t << ": " << r.err;
        EXPECT_EQ(r.out, std::string(t) + " " + PROBE_VERSION + "\n") << t;
    }
}

TEST(ProbeviewCli, GlInfoReportsCoreProfile) {
    REQUIRE_PROBEVIEW();
    auto r = run(pv() + " --gl-info");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("Core Profile"), std::string::npos) << r.out;
}

TEST(ProbeviewCli, UsageErrors) {
    REQUIRE_PROBEVIEW();
    std::string d = scratchDir("probeview_usage");
    std::string sh = furnaceJson(d);
    expectOneLineError(run(pv() + " --sh '" + sh + "' -o '" + d + "/v.png'"), 1, "no scene");
    expectOneLineError(run(pv() + " '" + sample("ground_box_sun.gltf") + "' -o '" + d + "/v.png'"), 1, "--sh");
    expectOneLineError(run(pv() + " '" + sample("ground_box_sun.gltf") + "' --sh '" + sh + "' -o '" + d + "/v.tga'"), 1,
                       ".png");
    expectOneLineError(
        run(pv() + " '" + sample("ground_box_sun.gltf") + "' --sh '" + sh + "' --size 0x5 -o '" + d + "/v.png'"), 1,
        "--size");
    expectOneLineError(
        run(pv() + " '" + sample("ground_box_sun.gltf") + "' --sh '" + sh + "' --filter box -o '" + d + "/v.png'"), 1,
        "--filter");
    expectOneLineError(run(pv() + " --sheet a.exr --light-depth b.json -o x"), 1, "together");
    expectOneLineError(run(pv() + " --bogus"), 1, "bogus");
    EXPECT_EQ(countFiles(d), 1);  // only furnace.json
}

TEST(ProbeviewCli, BadInputsExit2WithoutOutput) {
    REQUIRE_PROBEVIEW();
    std::string d = scratchDir("probeview_bad");
    std::string sh = furnaceJson(d);
    {
        std::ofstream f(d + "/bad.json");
        f << R"({"matrices": {"r": [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0]]}})";
    }
    expectOneLineError(
        run(pv() + " '" + sample("ground_box_sun.gltf") + "' --sh '" + d + "/bad.json' -o '" + d + "/v.png'"), 2,
        "matrices");
    expectOneLineError(run(pv() + " '" + d + "/missing.gltf' --sh '" + sh + "' -o '" + d + "/v.png'"), 2,
                       "missing.gltf");
    expectOneLineError(run(pv() + " --sheet '" + d + "/missing.exr' --sh '" + sh + "' -o '" + d + "/s.png'"), 2,
                       "missing.exr");
    expectOneLineError(
        run(pv() + " '" + sample("ground_box_sun.gltf") + "' --sh '" + sh + "' --camera nope -o '" + d + "/v.png'"), 1,
        "nope");
    {
        std::ofstream f(d + "/shadows.json");
        f << R"({"lights": [{"type": "laser", "maps": []}]})";
    }
    expectOneLineError(run(pv() + " '" + sample("ground_box_sun.gltf") + "' --sh '" + sh + "' --shadows '" + d +
                           "/shadows.json' -o '" + d + "/v.png'"),
                       2, "type");
    EXPECT_FALSE(fs::exists(d + "/v.png"));
    EXPECT_FALSE(fs::exists(d + "/s.png"));
    auto j = run(pv() + " '" + d + "/missing.gltf' --sh '" + sh + "' --json-errors -o '" + d + "/v.png'");
    EXPECT_EQ(j.exit_code, 2);
    auto obj = nlohmann::json::parse(j.err);
    EXPECT_EQ(obj["tool"], "probeview");
    EXPECT_EQ(obj["code"], 2);
    // --json-errors shapes the usage errors too (cli::parse applies it before parsing).
    auto u = run(pv() + " --no-such-option --json-errors");
    EXPECT_EQ(u.exit_code, 1);
    EXPECT_EQ(lineCount(u.err), 1) << u.err;
    auto uobj = nlohmann::json::parse(u.err);
    EXPECT_EQ(uobj["tool"], "probeview");
    EXPECT_EQ(uobj["code"], 1);
}

// --specular (docs/probeview.md#split-sum-shading): the sheet is written; usage and input errors
// exit 1 / 2 with one line and nothing written.
TEST(ProbeviewCli, SpecularSheetAndErrors) {
    REQUIRE_PROBEVIEW();
    if (!fs::exists(tool("specular"))) GTEST_SKIP() << "specular not built";
    std::string d = scratchDir("probeview_specular");
    std::string sh = furnaceJson(d);
    const std::string sp = "'" + tool("specular") + "'";
    auto r = run(sp + " '" + sample("furnace_latlong.exr") + "' --size 16 -q -o '" + d + "/c.ktx2' && " + sp +
                 " --lut '" + d + "/lut.exr' --lut-size 16 -q && " + sp + " --lut '" + d +
                 "/charlie.exr' --lut-kind charlie --lut-size 16 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string cube = " --specular '" + d + "/c.ktx2'", lut = " --lut '" + d + "/lut.exr'";
    r = run(pv() + cube + lut + " --sh '" + sh + "' --panel 64 -o '" + d + "/s.png'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(d + "/s.png"));
    const std::string out = " -o '" + d + "/x.png'";
    expectOneLineError(run(pv() + cube + out), 1, "--lut");
    expectOneLineError(run(pv() + lut + " --sheet '" + sample("furnace_latlong.exr") + "' --sh '" + sh + "'" + out), 1,
                       "--lut");
    expectOneLineError(run(pv() + " '" + sample("ground_box_sun.gltf") + "'" + cube + lut + out), 1, "--sh");
    r = run(pv() + " '" + sample("ground_box_sun.gltf") + "' --sh '" + sh + "'" + cube + lut + " --size 64x36 -o '" +
            d + "/v.png'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(d + "/v.png"));
    expectOneLineError(run(pv() + cube + " --sheet a.exr" + lut + out), 1, "together");
    expectOneLineError(run(pv() + " --specular '" + d + "/missing.ktx2'" + lut + out), 2, "missing.ktx2");
    {
        std::ofstream f(d + "/bad.ktx2");
        f << "not a KTX2 file at all";
    }
    expectOneLineError(run(pv() + " --specular '" + d + "/bad.ktx2'" + lut + out), 2, "KTX2");
    expectOneLineError(run(pv() + cube + " --lut '" + d + "/charlie.exr'" + out), 2, "charlie");
    r = run(sp + " '" + sample("furnace_latlong.exr") + "' --size 16 --level-roughness babylon -q -o '" + d +
            "/babylon.ktx2'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expectOneLineError(run(pv() + " --specular '" + d + "/babylon.ktx2'" + lut + out), 2, "roughness");
    expectOneLineError(run(pv() + cube + " --lut '" + d + "/missing.exr'" + out), 2, "missing.exr");
    EXPECT_FALSE(fs::exists(d + "/x.png"));
}

TEST(ProbeviewCli, OutputNotWritableExit4) {
    REQUIRE_PROBEVIEW();
    std::string d = scratchDir("probeview_out4");
    std::string sh = furnaceJson(d);
    auto r = run(pv() + " '" + sample("ground_box_sun.gltf") + "' --sh '" + sh + "' --size 64x48 -o '" + d +
                 "/no/such/dir/v.png'");
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
}

TEST(ProbeviewCli, ViewWritesPngAndExr) {
    REQUIRE_PROBEVIEW();
    std::string d = scratchDir("probeview_view");
    std::string sh = furnaceJson(d);
    for (const char* f : {"v.png", "v.exr"}) {
        auto r = run(pv() + " '" + sample("ground_box_sun.gltf") + "' --sh '" + sh + "' --size 96x64 -o '" + d + "/" +
                     f + "'");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_GT(fs::file_size(d + "/" + f), 100u);
    }
    EXPECT_EQ(countFiles(d), 3);  // no temporaries left
}

// -o -: the same PNG bytes on standard output as in a file, nothing on stderr; --light-depth
// (a folder of EXRs) refuses it.
TEST(ProbeviewCli, DashWritesThePngToStdout) {
    REQUIRE_PROBEVIEW();
    std::string d = scratchDir("probeview_stdout");
    std::string sh = furnaceJson(d);
    const std::string args = " '" + sample("ground_box_sun.gltf") + "' --sh '" + sh + "' --size 96x64 -q";
    auto file = run(pv() + args + " -o '" + d + "/v.png'");
    ASSERT_EQ(file.exit_code, 0) << file.err;
    auto out = run("cd '" + d + "' && " + pv() + args + " -o -");
    ASSERT_EQ(out.exit_code, 0) << out.err;
    EXPECT_EQ(out.err, "");
    std::ifstream f(d + "/v.png", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    EXPECT_EQ(out.out.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_EQ(out.out, bytes);
    EXPECT_EQ(countFiles(d), 2);  // furnace.json and v.png: no file named "-", no temporary
    expectOneLineError(
        run("cd '" + d + "' && " + pv() + " --light-depth '" + sh + "' '" + sample("ground_box_sun.gltf") + "' -o -"),
        1, "not a stream");
}

TEST(ProbeviewCli, LightDepthNamesMapsLikeShadowbake) {
    REQUIRE_PROBEVIEW();
    if (!fs::exists(tool("shadowbake"))) GTEST_SKIP() << "shadowbake not built";
    std::string d = scratchDir("probeview_ld");
    auto b =
        run("'" + tool("shadowbake") + "' '" + sample("ground_box_point.gltf") + "' -o '" + d + "/pt' --size 64 -q");
    ASSERT_EQ(b.exit_code, 0) << b.err;
    auto r =
        run(pv() + " --light-depth '" + d + "/pt.json' '" + sample("ground_box_point.gltf") + "' -o '" + d + "/gl'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(probe::test::slurp(d + "/pt.json"));
    int maps = 0;
    for (const auto& l : j["lights"])
        for (const auto& m : l["maps"]) {
            ++maps;
            EXPECT_TRUE(fs::exists(d + "/gl/" + m["file"].get<std::string>())) << m["file"];
        }
    EXPECT_EQ(maps, 6);
    EXPECT_EQ(countFiles(d + "/gl"), maps);
}

}  // namespace
