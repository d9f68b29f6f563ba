// SPDX-License-Identifier: Apache-2.0
// specular end to end: the mip chain files and JSON summary, the LUT, batch mode, and the error
// contract (exit codes 1/2, one line, no partial output) (docs/specular.md).
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <probe/image_io.h>
#include <probe/ktx2.h>
#include <probe/specular.h>

#include "cli_runner.h"

namespace probe::test {
namespace {

std::string specular() { return tool("specular"); }
std::string q(const std::string& s) { return "'" + s + "'"; }

void writeConstant(const std::string& path, int w, int h, float v) {
    ExrImage im;
    im.width = w, im.height = h;
    im.channel_names = {"R", "G", "B"};
    im.data.assign(3, std::vector<float>(size_t(w) * h, v));
    ASSERT_TRUE(writeExr(path, im).ok());
}

void expectCleanFailure(const RunResult& r, int code, const std::string& needle, const std::string& dir,
                        int files_before) {
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("specular: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(countFiles(dir), files_before);
}

TEST(SpecularCli, FurnaceChainAndSummary) {
    const std::string d = scratchDir("spec_furnace");
    writeConstant(d + "/f.exr", 64, 32, 1.0f);
    const RunResult r = run(specular() + " " + q(d + "/f.exr") + " --size 16 --levels 3 -o " + q(d + "/c_%l_%f.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["size"], 16);
    ASSERT_EQ(j["levels"].size(), 3u);
    const double rough[3] = {0.0, 0.5, 1.0};
    const char* faces[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(j["levels"][k]["size"], 16 >> k);
        EXPECT_DOUBLE_EQ(j["levels"][k]["roughness"].get<double>(), rough[k]);
        EXPECT_DOUBLE_EQ(j["levels"][k]["alpha"].get<double>(), rough[k] * rough[k]);
        for (int f = 0; f < 6; ++f) {
            const std::string name = d + "/c_" + std::to_string(k) + "_" + faces[f] + ".exr";
            EXPECT_EQ(j["levels"][k]["files"][f], name);
            auto img = readImage(name);
            ASSERT_TRUE(img.ok()) << name;
            EXPECT_EQ(img->width, 16 >> k);
            for (float v : img->rgb) ASSERT_NEAR(v, 1.0f, 1e-5) << name;
        }
    }
    EXPECT_EQ(countFiles(d), 1 + 18);
}

TEST(SpecularCli, LutFileEqualsTheLibrary) {
    const std::string d = scratchDir("spec_lut");
    const RunResult r = run(specular() + " --lut " + q(d + "/lut.exr") + " --lut-size 8 --lut-kind ggx-multiscatter");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto img = readImage(d + "/lut.exr");
    ASSERT_TRUE(img.ok());
    ASSERT_EQ(img->width, 8);
    // Row 1 (roughness 1.5/8), column 6 (n.v = 6.5/8): R, G as brdfLutValue gives them, B absent (0).
    const glm::dvec2 v = brdfLutValue(BrdfLutKind::GgxMultiscatter, 6.5 / 8, 1.5 / 8);
    EXPECT_FLOAT_EQ(img->rgb[(8 + 6) * 3], float(v.x));
    EXPECT_FLOAT_EQ(img->rgb[(8 + 6) * 3 + 1], float(v.y));
}

// --lut NAME.png: a 16-bit RGB PNG, read back through OpenImageIO (values code/65535): every
// texel within half a code of the library's table, B = 0, and the header says 16-bit RGB.
TEST(SpecularCli, LutPng16ReadBack) {
    const std::string d = scratchDir("spec_lut_png");
    // charlie exceeds 1 (up to 2.76 at 16^2): refused as a PNG, with no output.
    expectCleanFailure(run(specular() + " --lut " + q(d + "/c.png") + " --lut-size 16 --lut-kind charlie"), 1,
                       "EXR only", d, 0);
    for (const char* kind : {"ggx", "ggx-multiscatter"}) {
        const std::string path = d + "/lut_" + kind + ".png";
        const RunResult r = run(specular() + " --lut " + q(path) + " --lut-size 16 --lut-kind " + kind);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        auto img = readImage(path);
        ASSERT_TRUE(img.ok()) << img.error().message;
        ASSERT_EQ(img->width, 16);
        EXPECT_EQ(img->info.file_channels, 3);
        EXPECT_TRUE(img->info.ldr);
        auto lut = brdfLut(*parseBrdfLutKind(kind), 16);
        ASSERT_TRUE(lut.ok());
        for (size_t t = 0; t < 256; ++t) {
            for (size_t c = 0; c < 2; ++c) {
                // The tables lie in [0, 1] up to quadrature rounding (E[G_vis] reaches 1 + 1.3e-6).
                const double v = lut->rg[2 * t + c], want = std::clamp(v, 0.0, 1.0);
                ASSERT_LE(std::abs(v - want), 1e-5) << kind << " " << v;
                ASSERT_NEAR(img->rgb[3 * t + c], want, 0.5 / 65535 + 1e-7) << kind << " " << t << " " << c;
            }
            ASSERT_EQ(img->rgb[3 * t + 2], 0.0f);
        }
        // 16 bits per channel: the PNG IHDR bit depth (byte 24) and colour type 2 (RGB, byte 25).
        std::FILE* f = std::fopen(path.c_str(), "rb");
        unsigned char head[26] = {};
        ASSERT_EQ(std::fread(head, 1, 26, f), 26u);
        std::fclose(f);
        EXPECT_EQ(head[24], 16);
        EXPECT_EQ(head[25], 2);
    }
}

TEST(SpecularCli, Ktx2ReadBack) {
    const std::string d = scratchDir("spec_ktx2");
    writeConstant(d + "/f.exr", 64, 32, 0.5f);
    const RunResult r =
        run(specular() + " " + q(d + "/f.exr") + " --size 8 --levels 3 --pixel-format rgba32f -o " + q(d + "/c.ktx2"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["levels"][2]["files"][0], d + "/c.ktx2");
    const std::string bytes = slurp(d + "/c.ktx2");
    auto cube = decodeKtx2Cube(std::vector<uint8_t>(bytes.begin(), bytes.end()));
    ASSERT_TRUE(cube.ok()) << cube.error().message;
    ASSERT_EQ(cube->levels.size(), 3u);
    for (const auto& lv : cube->levels)
        for (float v : lv.rgb) ASSERT_NEAR(v, 0.5f, 1e-5);
    EXPECT_EQ(countFiles(d), 2);
}

TEST(SpecularCli, BatchOutDir) {
    const std::string d = scratchDir("spec_batch");
    writeConstant(d + "/a.exr", 32, 16, 2.0f);
    writeConstant(d + "/b.exr", 32, 16, 3.0f);
    const RunResult r = run(specular() + " " + q(d + "/a.exr") + " " + q(d + "/b.exr") + " --size 4 --out-dir " +
                            q(d + "/out") + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(countFiles(d + "/out"), 12);
    auto img = readImage(d + "/out/b_0_nz.exr");
    ASSERT_TRUE(img.ok());
    EXPECT_NEAR(img->rgb[0], 3.0f, 1e-5);
}

TEST(SpecularCli, BadOptionsExitOneWithNoOutput) {
    const std::string d = scratchDir("spec_bad");
    writeConstant(d + "/f.exr", 64, 32, 1.0f);
    const std::string base = specular() + " " + q(d + "/f.exr") + " -o " + q(d + "/c_%l_%f.exr");
    expectCleanFailure(run(base + " --size 24"), 1, "power of two", d, 1);
    expectCleanFailure(run(base + " --size 16 --levels 6"), 1, "1..5", d, 1);
    expectCleanFailure(run(specular() + " " + q(d + "/f.exr") + " --size 16 -o " + q(d + "/c.exr")), 1, "%f", d, 1);
    expectCleanFailure(run(specular() + " " + q(d + "/f.exr") + " --size 16"), 1, "no output", d, 1);
    expectCleanFailure(run(specular() + " --lut " + q(d + "/l.exr") + " --lut-kind beckmann"), 1, "--lut-kind", d, 1);
    expectCleanFailure(
        run(specular() + " " + q(d + "/f.exr") + " --size 16 -o " + q(d + "/c.ktx2") + " --pixel-format rgb9e5"), 1,
        "--pixel-format", d, 1);
    const std::string in = specular() + " " + q(d + "/f.exr") + " --size 16 ";
    expectCleanFailure(run(in + "--format png -o " + q(d + "/x/")), 1, "--format", d, 1);
    expectCleanFailure(run(in + "--format gltf -o " + q(d + "/notadir")), 1, "-o DIR/", d, 1);
    expectCleanFailure(run(in + "--format gltf --level-roughness babylon -o " + q(d + "/g/")), 1, "linear", d, 1);
    expectCleanFailure(run(in + "--format babylon-env --levels 3 -o " + q(d + "/e.env")), 1, "--levels 5", d, 1);
    expectCleanFailure(run(in + "--level-roughness cubic -o " + q(d + "/c.ktx2")), 1, "--level-roughness", d, 1);
    expectCleanFailure(run(in + "--inject " + q(d + "/s.gltf") + " -o " + q(d + "/out.json")), 1, "OUT.gltf", d, 1);
    expectCleanFailure(run(in + "--inject " + q(d + "/s.gltf") + " --format ktx2 -o " + q(d + "/c.ktx2")), 1,
                       "--inject", d, 1);
    expectCleanFailure(run(in + "--format babylon-env --out-dir " + q(d)), 1, "--out-dir", d, 1);
    const RunResult j = run(base + " --size 24 --json-errors");
    EXPECT_EQ(j.exit_code, 1);
    const auto e = nlohmann::json::parse(j.err);
    EXPECT_EQ(e["tool"], "specular");
}

TEST(SpecularCli, UnreadableInputExitsTwoWithNoOutput) {
    const std::string d = scratchDir("spec_unreadable");
    expectCleanFailure(run(specular() + " " + q(d + "/missing.exr") + " --size 16 -o " + q(d + "/c_%l_%f.exr")), 2,
                       "missing.exr", d, 0);
    {
        std::FILE* f = std::fopen((d + "/junk.exr").c_str(), "wb");
        std::fputs("not an image", f);
        std::fclose(f);
    }
    expectCleanFailure(run(specular() + " " + q(d + "/junk.exr") + " --size 16 -o " + q(d + "/c_%l_%f.exr")), 2,
                       "junk.exr", d, 1);
}

// --inject with a scene that is missing, not JSON or not glTF 2.0: exit 2 naming the scene, and
// neither the merged scene nor any PNG is written.
TEST(SpecularCli, BadInjectSceneExitsTwoWithNoOutput) {
    const std::string d = scratchDir("spec_inject");
    writeConstant(d + "/f.exr", 64, 32, 1.0f);
    auto write = [&](const std::string& name, const std::string& text) {
        std::FILE* f = std::fopen((d + "/" + name).c_str(), "wb");
        std::fputs(text.c_str(), f);
        std::fclose(f);
    };
    write("junk.gltf", "{\"asset\": ");
    write("old.gltf", "{\"asset\": {\"version\": \"1.0\"}}");
    const std::string in = specular() + " " + q(d + "/f.exr") + " --size 16 --levels 2 -o " + q(d + "/out.gltf");
    expectCleanFailure(run(in + " --inject " + q(d + "/missing.gltf")), 2, "missing.gltf", d, 3);
    expectCleanFailure(run(in + " --inject " + q(d + "/junk.gltf")), 2, "not a JSON glTF", d, 3);
    expectCleanFailure(run(in + " --inject " + q(d + "/old.gltf")), 2, "glTF 2.0", d, 3);
    // A folder output is not left behind when the input is unreadable.
    expectCleanFailure(run(specular() + " " + q(d + "/none.exr") + " --size 16 --format gltf -o " + q(d + "/new/")), 2,
                       "none.exr", d, 3);
    EXPECT_FALSE(std::filesystem::exists(d + "/new"));
}

}  // namespace
}  // namespace probe::test
