// SPDX-License-Identifier: Apache-2.0
// probediff end to end, on outputs of the real shproject, irradiance and shadowbake: identical
// reruns and reruns with another --threads pass with every difference exactly 0; known
// perturbations (a 45-degree rotation of the environment, a map scaled by 1.01, a block of
// shadow texels moved, a matrix element changed) give the known numbers; different kinds,
// conventions and unreadable files exit 2 with one line.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <probe/image_io.h>
#include <probe/ktx2.h>

#include "cli_runner.h"

namespace {

using namespace probe::test;
namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kDiffers = 5;

std::string q(const std::string& s) { return "'" + s + "'"; }
std::string data(const std::string& name) { return std::string(PROBE_TEST_DATA_DIR) + "/" + name; }

RunResult diff(const std::string& a, const std::string& b, const std::string& extra = "") {
    return run(tool("probediff") + " " + q(a) + " " + q(b) + " " + extra);
}

json diffJson(const std::string& a, const std::string& b, int expect_exit, const std::string& extra = "") {
    const RunResult r = diff(a, b, "--json " + extra);
    EXPECT_EQ(r.exit_code, expect_exit) << r.err;
    EXPECT_EQ(r.err, "");
    return json::parse(r.out);
}

void expectOneLineError(const RunResult& r, const std::string& needle) {
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("probediff: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

void writeFile(const std::string& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary);
    f << text;
}

// ---------------------------------------------------------------------------------------------
// SH JSON

class ProbediffSh : public ::testing::Test {
protected:
    void SetUp() override {
        dir = scratchDir("probediff_sh");
        a = dir + "/a.json";
        ASSERT_EQ(
            run(tool("shproject") + " " + q(data("sky_sun_latlong.exr")) + " -o " + q(a) + " --threads 2").exit_code,
            0);
    }
    std::string dir, a;
};

TEST_F(ProbediffSh, RerunAndOtherThreadCountAreExactlyEqual) {
    const std::string b = dir + "/b.json", c = dir + "/c.json";
    ASSERT_EQ(run(tool("shproject") + " " + q(data("sky_sun_latlong.exr")) + " -o " + q(b) + " --threads 2").exit_code,
              0);
    ASSERT_EQ(run(tool("shproject") + " " + q(data("sky_sun_latlong.exr")) + " -o " + q(c) + " --threads 1").exit_code,
              0);
    for (const std::string& other : {b, c}) {
        const json j = diffJson(a, other, 0);
        EXPECT_EQ(j["kind"], "sh");
        EXPECT_EQ(j["result"], "within tolerance");
        for (const char* ch : {"r", "g", "b", "luminance"}) {
            EXPECT_EQ(j["sh"]["irradiance"][ch]["max_abs"], 0.0);
            EXPECT_EQ(j["sh"]["irradiance"][ch]["rms_abs"], 0.0);
            EXPECT_EQ(j["sh"]["irradiance"][ch]["max_rel"], 0.0);
        }
        for (const json& band : j["sh"]["bands"]) EXPECT_EQ(band["max_abs_radiance"], json::array({0.0, 0.0, 0.0}));
    }
    const RunResult text = diff(a, b);
    EXPECT_EQ(text.exit_code, 0);
    EXPECT_EQ(lineCount(text.out), 1);
    EXPECT_NE(text.out.find("within tolerance"), std::string::npos) << text.out;
    EXPECT_EQ(diff(a, b, "-q").out, "");
}

// E(n) = n^T M n from the "matrices" of shproject's JSON (rows), per channel.
struct Quadric {
    double m[3][4][4];
};

Quadric readMatrices(const std::string& path) {
    std::ifstream f(path);
    const json j = json::parse(f);
    Quadric out{};
    const char* names[3] = {"r", "g", "b"};
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 4; ++r)
            for (int k = 0; k < 4; ++k) out.m[c][r][k] = j["matrices"][names[c]][size_t(r)][size_t(k)].get<double>();
    return out;
}

double quadric(const double (&m)[4][4], const double n[3]) {
    const double v[4] = {n[0], n[1], n[2], 1.0};
    double s = 0.0;
    for (int r = 0; r < 4; ++r)
        for (int k = 0; k < 4; ++k) s += v[r] * m[r][k] * v[k];
    return s;
}

// The oracle: max over the sphere of f, from a 10^6-point Fibonacci set, the best point then
// refined by a shrinking (theta, phi) grid search (independent of probediff's secular equation).
template <class F>
double denseMax(F f, double best_dir[3]) {
    constexpr int kN = 1000000;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    double best = -INFINITY, bt = 0.0, bp = 0.0;
    for (int i = 0; i < kN; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / kN, t = std::acos(z), p = golden * i;
        const double n[3] = {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), z};
        const double v = f(n);
        if (v > best) best = v, bt = t, bp = p;
    }
    for (double step = 4e-3; step > 1e-12; step *= 0.5)
        for (bool moved = true; moved;) {
            moved = false;
            for (int dt = -1; dt <= 1; ++dt)
                for (int dp = -1; dp <= 1; ++dp) {
                    const double t = bt + dt * step, p = bp + dp * step;
                    const double n[3] = {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
                    const double v = f(n);
                    if (v > best) best = v, bt = t, bp = p, moved = true;
                }
        }
    best_dir[0] = std::sin(bt) * std::cos(bp);
    best_dir[1] = std::sin(bt) * std::sin(bp);
    best_dir[2] = std::cos(bt);
    return best;
}

// The sample sky against itself rotated by 45 degrees about +Y: the worst irradiance difference
// equals the analytic n^T (M_A - M_B) n maximised over dense directions, to 1e-6 relative.
TEST_F(ProbediffSh, RotatedEnvironmentAgainstTheDenseQuadricOracle) {
    const std::string b = dir + "/rotated.json";
    ASSERT_EQ(run(tool("shproject") + " " + q(data("sky_sun_latlong.exr")) + " --rotate-y 45 -o " + q(b)).exit_code, 0);
    const json j = diffJson(a, b, kDiffers);
    EXPECT_EQ(j["result"], "differs");
    EXPECT_EQ(j["sh"]["transform_differs"], true);
    EXPECT_EQ(j["sh"]["max_method"], "exact");
    const Quadric ma = readMatrices(a), mb = readMatrices(b);
    const double w[3] = {0.2126, 0.7152, 0.0722};
    const char* names[4] = {"r", "g", "b", "luminance"};
    for (int c = 0; c < 4; ++c) {
        auto e = [&](const Quadric& m, const double n[3]) {
            if (c < 3) return quadric(m.m[c], n);
            return w[0] * quadric(m.m[0], n) + w[1] * quadric(m.m[1], n) + w[2] * quadric(m.m[2], n);
        };
        auto absDiff = [&](const double n[3]) { return std::abs(e(ma, n) - e(mb, n)); };
        double dir_oracle[3], dir_e[3];
        const double max_abs = denseMax(absDiff, dir_oracle);
        const double max_e = denseMax([&](const double n[3]) { return e(mb, n); }, dir_e);
        const json& r = j["sh"]["irradiance"][names[c]];
        SCOPED_TRACE(names[c]);
        EXPECT_NEAR(r["max_abs"].get<double>(), max_abs, 1e-6 * max_abs);
        EXPECT_NEAR(r["max_e"].get<double>(), max_e, 1e-6 * max_e);
        EXPECT_NEAR(r["max_rel"].get<double>(), max_abs / max_e, 1e-6 * max_abs / max_e);
        // the reported direction attains the reported maximum of the quadric difference
        const double n[3] = {r["worst_direction"][0].get<double>(), r["worst_direction"][1].get<double>(),
                             r["worst_direction"][2].get<double>()};
        EXPECT_NEAR(absDiff(n), r["max_abs"].get<double>(), 1e-9 * max_abs);
        EXPECT_GT(max_abs, 0.1 * max_e);  // a sun turned by 45 degrees: far from a rounding error
    }
    const RunResult text = diff(a, b);
    EXPECT_EQ(text.exit_code, kDiffers);
    EXPECT_NE(text.out.find("DIFFERS"), std::string::npos) << text.out;
}

TEST_F(ProbediffSh, ConventionMismatchIsNotComparable) {
    const std::string h = dir + "/hann.json", o3 = dir + "/order3.json";
    ASSERT_EQ(run(tool("shproject") + " " + q(data("sky_sun_latlong.exr")) + " --window hann -o " + q(h)).exit_code, 0);
    ASSERT_EQ(run(tool("shproject") + " " + q(data("sky_sun_latlong.exr")) + " --order 3 -o " + q(o3)).exit_code, 0);
    expectOneLineError(diff(a, h), "convention.window 'none' (A) vs 'hann' (B)");
    expectOneLineError(diff(a, o3), "convention.order '2' (A) vs '3' (B)");
    expectOneLineError(diff(a, h, "--json"), "SH conventions differ");
}

// ---------------------------------------------------------------------------------------------
// Kinds and unreadable files

TEST(ProbediffInputs, DifferentKindsAndUnreadableFiles) {
    const std::string dir = scratchDir("probediff_inputs");
    const std::string sh = dir + "/sh.json", exr = data("sky_sun_latlong.exr");
    ASSERT_EQ(run(tool("shproject") + " " + q(exr) + " -o " + q(sh)).exit_code, 0);
    expectOneLineError(diff(sh, exr), "different kinds: sh (A) vs environment (B)");
    expectOneLineError(diff(sh, dir + "/missing.json"), "missing.json: cannot open file");
    writeFile(dir + "/empty.exr", "");
    expectOneLineError(diff(exr, dir + "/empty.exr"), "empty.exr: empty file");
    const std::string bytes = slurp(exr);
    writeFile(dir + "/truncated.exr", bytes.substr(0, bytes.size() / 2));
    expectOneLineError(diff(exr, dir + "/truncated.exr"), "truncated.exr");
    writeFile(dir + "/broken.json", "{\"radiance\": [[1, 2, 3]");
    expectOneLineError(diff(sh, dir + "/broken.json"), "broken.json: malformed JSON");
    writeFile(dir + "/other.json", "{\"hello\": 1}");
    expectOneLineError(diff(sh, dir + "/other.json"), "neither shproject's SH JSON");
    writeFile(dir + "/cube.ktx2", std::string("\xABKTX 20\xBB\r\n\x1A\n", 12) + std::string(64, '\0'));
    expectOneLineError(diff(dir + "/cube.ktx2", dir + "/cube.ktx2"), "KTX2");
    ASSERT_EQ(run(tool("shproject") + " " + q(exr) + " --format threejs -o " + q(dir + "/three.json")).exit_code, 0);
    expectOneLineError(diff(dir + "/three.json", sh), "engine profile");
    ASSERT_EQ(
        run(tool("shadowbake") + " " + q(data("ground_box_sun.gltf")) + " --size 16 -o " + q(dir + "/s")).exit_code, 0);
    const std::string map =
        dir + "/" + json::parse(slurp(dir + "/s.json"))["lights"][0]["maps"][0]["file"].get<std::string>();
    expectOneLineError(diff(map, exr), "shadow-map EXR");
    expectOneLineError(diff(dir, sh), "is a directory");
}

TEST(ProbediffInputs, UsageErrors) {
    EXPECT_EQ(run(tool("probediff")).exit_code, 1);
    EXPECT_EQ(run(tool("probediff") + " a b --min-agree 2").exit_code, 1);
    EXPECT_EQ(run(tool("probediff") + " a b --tol-e -1").exit_code, 1);
    const RunResult j = run(tool("probediff") + " a --json-errors");
    EXPECT_EQ(j.exit_code, 1);
    EXPECT_EQ(json::parse(j.err)["code"], 1);
}

// ---------------------------------------------------------------------------------------------
// Environment / irradiance EXRs

class ProbediffEnv : public ::testing::Test {
protected:
    void SetUp() override { dir = scratchDir("probediff_env"); }
    std::string irradiance(const std::string& name, const std::string& args) {
        const std::string out = dir + "/" + name;
        const RunResult r = run(tool("irradiance") + " " + args + " -o " + q(out));
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return out;
    }
    std::string dir;
};

TEST_F(ProbediffEnv, ExactMapsOfAnotherThreadCountAreExactlyEqual) {
    const std::string in = q(data("sky_sun_latlong.exr"));
    const std::string a = irradiance("a.exr", in + " --method exact --threads 2");
    const std::string b = irradiance("b.exr", in + " --method exact --threads 1");
    const json j = diffJson(a, b, 0);
    EXPECT_EQ(j["kind"], "environment");
    EXPECT_EQ(j["environment"]["layout"]["layout"], "latlong");
    EXPECT_EQ(j["environment"]["texels"], 128 * 64);
    for (const char* ch : {"r", "g", "b", "luminance"})
        for (const char* m : {"mean_rel", "rms_rel", "max_rel", "percentile_rel", "max_abs"})
            EXPECT_EQ(j["environment"]["channels"][ch][m], 0.0) << ch << " " << m;
}

// Every texel of A scaled by 1.01: 1 % everywhere (to float32 rounding of the scaled value).
TEST_F(ProbediffEnv, ScaledByOnePercentReportsOnePercent) {
    const std::string b = irradiance("b.exr", q(data("studio_latlong.exr")) + " --method exact");
    probe::ReadOptions ro;
    probe::Result<probe::Image> img = probe::readImage(b, ro);
    ASSERT_TRUE(img.ok());
    probe::ExrImage x;
    x.width = img->width;
    x.height = img->height;
    x.channel_names = {"R", "G", "B"};
    x.data.assign(3, std::vector<float>(size_t(x.width) * x.height));
    for (size_t k = 0; k < x.data[0].size(); ++k)
        for (int c = 0; c < 3; ++c) x.data[size_t(c)][k] = float(1.01 * img->rgb[3 * k + size_t(c)]);
    for (const auto& [key, value] : img->info.string_attributes)
        if (key.rfind("probe:", 0) == 0 || key == "irradianceNormalization") x.string_attributes[key] = value;
    const std::string a = dir + "/scaled.exr";
    ASSERT_TRUE(probe::writeExrAtomic(a, x).ok());
    const json j = diffJson(a, b, kDiffers);
    for (const char* ch : {"r", "g", "b", "luminance"})
        for (const char* m : {"mean_rel", "rms_rel", "max_rel", "percentile_rel"})
            EXPECT_NEAR(j["environment"]["channels"][ch][m].get<double>(), 0.01, 1.2e-7) << ch << " " << m;
    EXPECT_EQ(diff(a, b, "--tol-e 0.0101").exit_code, 0);
    EXPECT_EQ(diff(a, b, "--tol 0.0101").exit_code, 0);
    EXPECT_NE(diff(a, b).out.find("max rel 1.000e-02"), std::string::npos);
}

TEST_F(ProbediffEnv, LayoutsAndNormalisationsThatDiffer) {
    const std::string sh = dir + "/sky.json";
    ASSERT_EQ(run(tool("shproject") + " " + q(data("sky_sun_latlong.exr")) + " -o " + q(sh)).exit_code, 0);
    const std::string ll = irradiance("ll.exr", "--sh " + q(sh));
    const std::string cross = irradiance("cross.exr", "--sh " + q(sh) + " --layout hcross --face 64");
    const std::string pi = irradiance("pi.exr", "--sh " + q(sh) + " --normalize E/pi");
    expectOneLineError(diff(ll, cross), "layouts differ: latlong 128x64 gltf (A) vs hcross 256x192 (B); --resample");
    expectOneLineError(diff(ll, pi), "irradianceNormalization 'E' (A) vs 'E/pi' (B)");
    // The same order-2 irradiance on cube faces, resampled bilinearly at the lat-long texels: the
    // interpolation error is O(h^2), so doubling the face size divides it by about 4.
    const std::string fine = irradiance("fine.exr", "--sh " + q(sh) + " --layout hcross --face 128");
    const json j64 = diffJson(ll, cross, kDiffers, "--resample");
    const json j128 = diffJson(ll, fine, kDiffers, "--resample");
    EXPECT_EQ(j64["environment"]["resampled"], true);
    const double e64 = j64["environment"]["channels"]["luminance"]["max_abs"].get<double>();
    const double e128 = j128["environment"]["channels"]["luminance"]["max_abs"].get<double>();
    EXPECT_GT(e64 / e128, 3.0) << e64 << " " << e128;
    EXPECT_LT(e64 / e128, 5.0) << e64 << " " << e128;
}

// ---------------------------------------------------------------------------------------------
// Prefiltered cubes (specular's KTX2)

class ProbediffCube : public ::testing::Test {
protected:
    void SetUp() override { dir = scratchDir("probediff_cube"); }
    std::string specular(const std::string& name, const std::string& args) {
        const std::string out = dir + "/" + name;
        const RunResult r =
            run(tool("specular") + " " + q(data("sky_sun_latlong.exr")) + " --size 16 " + args + " -q -o " + q(out));
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return out;
    }
    static probe::KtxCube read(const std::string& path) {
        probe::Result<probe::KtxCube> c = probe::readKtx2CubeFile(path);
        EXPECT_TRUE(c.ok()) << c.error().message;
        return c.ok() ? *c : probe::KtxCube{};
    }
    void write(const std::string& path, const probe::KtxCube& c) {
        // the encoder adds KTXorientation and KTXwriter itself: put the others back unchanged
        std::vector<std::pair<std::string, std::string>> kv;
        for (const auto& p : c.key_values)
            if (p.first != "KTXorientation" && p.first != "KTXwriter") kv.push_back(p);
        auto bytes = probe::encodeKtx2Cube(c.levels, c.format, kv);
        ASSERT_TRUE(bytes.ok());
        writeFile(path, std::string(bytes->begin(), bytes->end()));
    }
    std::string dir;
};

TEST_F(ProbediffCube, RerunWithAnotherThreadCountIsExactlyEqual) {
    const std::string a = specular("a.ktx2", "--levels 3 --threads 2");
    const std::string b = specular("b.ktx2", "--levels 3 --threads 1");
    const json j = diffJson(a, b, 0);
    EXPECT_EQ(j["kind"], "cube");
    ASSERT_EQ(j["cube"]["levels"].size(), 3u);
    for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(j["cube"]["levels"][k]["size"], 16 >> k);
        EXPECT_EQ(j["cube"]["levels"][k]["texels"], 6 * (16 >> k) * (16 >> k));
        for (const char* ch : {"r", "g", "b", "luminance"})
            EXPECT_EQ(j["cube"]["levels"][k]["channels"][ch]["max_rel"], 0.0) << k << " " << ch;
    }
    EXPECT_NE(diff(a, b).out.find("cube 3 level(s) of 16^2"), std::string::npos);
}

// Half floats against the float32 chain: each texel is off by its half rounding, at most 2^-11
// relative (the values of this sky are normal halves), and not 0 everywhere.
TEST_F(ProbediffCube, HalfAgainstFloatIsWithinHalfRounding) {
    const std::string h = specular("h.ktx2", "--levels 2 --pixel-format rgba16f");
    const std::string f = specular("f.ktx2", "--levels 2 --pixel-format rgba32f");
    const json j = diffJson(h, f, 0);
    for (int k = 0; k < 2; ++k)
        for (const char* ch : {"r", "g", "b"}) {
            const double m = j["cube"]["levels"][k]["channels"][ch]["max_rel"].get<double>();
            EXPECT_LE(m, std::ldexp(1.0, -11)) << k << " " << ch;
            EXPECT_GT(m, 0.0) << k << " " << ch;
        }
}

TEST_F(ProbediffCube, ScaledLevelAndChainsThatDiffer) {
    const std::string b = specular("b.ktx2", "--levels 3 --pixel-format rgba32f");
    probe::KtxCube c = read(b);
    ASSERT_EQ(c.levels.size(), 3u);
    for (float& v : c.levels[2].rgb) v = float(1.01 * double(v));
    const std::string a = dir + "/scaled.ktx2";
    write(a, c);
    const json j = diffJson(a, b, kDiffers);
    EXPECT_EQ(j["cube"]["levels"][0]["channels"]["luminance"]["max_rel"], 0.0);
    EXPECT_EQ(j["cube"]["levels"][1]["channels"]["luminance"]["max_rel"], 0.0);
    EXPECT_NEAR(j["cube"]["levels"][2]["channels"]["luminance"]["max_rel"].get<double>(), 0.01, 1.2e-7);
    EXPECT_NE(j["reason"].get<std::string>().find("level 2: "), std::string::npos) << j["reason"];
    EXPECT_EQ(diff(a, b, "--tol-e 0.0101").exit_code, 0);

    expectOneLineError(diff(specular("two.ktx2", "--levels 2"), b), "cube chains differ: levels '2' (A) vs '3' (B)");
    for (auto& [key, value] : c.key_values)
        if (key == "probe:roughness") value = "0 0.25 1";
    const std::string r = dir + "/roughness.ktx2";
    write(r, c);
    expectOneLineError(diff(r, b), "level 1 roughness '0.25' (A) vs '0.5' (B)");
    const std::string bytes = slurp(b);
    writeFile(dir + "/cut.ktx2", bytes.substr(0, bytes.size() - 100));
    expectOneLineError(diff(dir + "/cut.ktx2", b), "cut.ktx2: KTX2: level 0 is outside the file");
    expectOneLineError(diff(b, data("sky_sun_latlong.exr")), "different kinds: cube (A) vs environment (B)");
}

// ---------------------------------------------------------------------------------------------
// Shadow maps

class ProbediffShadow : public ::testing::Test {
protected:
    void SetUp() override { dir = scratchDir("probediff_shadow"); }
    std::string bake(const std::string& name, const std::string& scene, const std::string& args, int size = 64) {
        fs::create_directories(dir + "/" + name);
        const std::string prefix = dir + "/" + name + "/set";
        const RunResult r = run(tool("shadowbake") + " " + q(data(scene)) + " --size " + std::to_string(size) + " -o " +
                                q(prefix) + " " + args);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return prefix + ".json";
    }
    std::string dir;
};

TEST_F(ProbediffShadow, RerunsWithAnotherThreadCountAgreeEverywhere) {
    for (const char* scene : {"ground_box_sun.gltf", "ground_box_point.gltf"}) {
        SCOPED_TRACE(scene);
        const std::string a = bake("a", scene, "--threads 2"), b = bake("b", scene, "--threads 1");
        const json j = diffJson(a, b, 0);
        EXPECT_EQ(j["kind"], "shadow");
        EXPECT_TRUE(j["shadow"]["only_in_a"].empty());
        EXPECT_FALSE(j["shadow"]["maps"].empty());
        for (const json& m : j["shadow"]["maps"]) {
            EXPECT_EQ(m["agree"], 64 * 64);
            EXPECT_EQ(m["agree_share"], 1.0);
            EXPECT_EQ(m["max_depth_diff"], 0.0);
            EXPECT_EQ(m["matrix_max_diff"], 0.0);
            EXPECT_EQ(m["covered_a_only"], 0);
        }
    }
    EXPECT_EQ(json::parse(slurp(dir + "/a/set.json"))["lights"][0]["maps"].size(), 6u);  // the point light's faces
}

// Map Z of A with a 8x4 block of covered texels pushed 0.25 m away, and 5 covered texels
// emptied: 32 depth mismatches and 5 coverage mismatches, exactly.
TEST_F(ProbediffShadow, MovedBlockOfTexelsIsCounted) {
    const std::string b = bake("b", "ground_box_sun.gltf", "");
    fs::copy(dir + "/b", dir + "/a");
    const std::string a = dir + "/a/set.json";
    const std::string map = dir + "/a/" + json::parse(slurp(a))["lights"][0]["maps"][0]["file"].get<std::string>();
    probe::ReadOptions ro;
    ro.channels = "Z";
    probe::Result<probe::Image> img = probe::readImage(map, ro);
    ASSERT_TRUE(img.ok());
    std::vector<float> z(img->rgb.size() / 3);
    for (size_t k = 0; k < z.size(); ++k) z[k] = img->rgb[3 * k];
    int moved = 0, emptied = 0;
    for (int y = 28; y < 32; ++y)
        for (int x = 20; x < 28; ++x) {
            ASSERT_TRUE(std::isfinite(z[size_t(y) * 64 + x]));  // the ground under the box
            z[size_t(y) * 64 + x] += 0.25f;
            ++moved;
        }
    for (size_t k = 0; k < z.size() && emptied < 5; ++k)  // the first 5 covered texels, rows 0-27
        if (k < size_t(28) * 64 && std::isfinite(z[k])) {
            z[k] = INFINITY;
            ++emptied;
        }
    ASSERT_EQ(emptied, 5);
    probe::ExrImage out;
    out.width = out.height = 64;
    out.channel_names = {"Z"};
    out.data = {z};
    ASSERT_TRUE(probe::writeExrAtomic(map, out).ok());
    const json j = diffJson(a, b, kDiffers);
    const json& m = j["shadow"]["maps"][0];
    EXPECT_EQ(m["depth_mismatch"], moved);
    EXPECT_EQ(m["covered_b_only"], emptied);
    EXPECT_EQ(m["covered_a_only"], 0);
    EXPECT_EQ(m["agree"], 64 * 64 - moved - emptied);
    EXPECT_NEAR(m["max_depth_diff"].get<double>(), 0.25, 1e-6);
    EXPECT_EQ(m["matrix_max_diff"], 0.0);
    // with a depth tolerance of 0.3 m only the coverage mismatches remain
    const json loose = diffJson(a, b, kDiffers, "--tol-depth 0.3");
    EXPECT_EQ(loose["shadow"]["maps"][0]["depth_mismatch"], 0);
    EXPECT_EQ(diff(a, b, "--tol-depth 0.3 --min-agree 0.998").exit_code, 0);  // 5/4096 = 0.12 %
}

TEST_F(ProbediffShadow, PerturbedMatrixElementAndChangedSet) {
    const std::string b = bake("b", "ground_box_sun.gltf", "");
    fs::copy(dir + "/b", dir + "/a");
    const std::string a = dir + "/a/set.json";
    json side = json::parse(slurp(a));
    const double before = side["lights"][0]["maps"][0]["shadowMatrix"][12].get<double>();
    side["lights"][0]["maps"][0]["shadowMatrix"][12] = before + 1e-3;
    writeFile(a, side.dump(2));
    const json j = diffJson(a, b, kDiffers);
    const json& m = j["shadow"]["maps"][0];
    EXPECT_NEAR(m["matrix_max_diff"].get<double>(), 1e-3, 1e-12);
    EXPECT_EQ(m["matrix_worst"], "shadowMatrix[3][0]");
    EXPECT_EQ(m["agree_share"], 1.0);
    EXPECT_NE(j["reason"].get<std::string>().find("shadowMatrix[3][0]"), std::string::npos);
    // a set with other lights: the maps of each side are listed, and the sets differ
    const std::string spot = bake("spot", "ground_box_spot.gltf", "");
    const json s = diffJson(spot, b, kDiffers);
    EXPECT_FALSE(s["shadow"]["only_in_a"].empty());
    EXPECT_FALSE(s["shadow"]["only_in_b"].empty());
    // another --size is not comparable texel by texel
    const std::string big = bake("big", "ground_box_sun.gltf", "", 32);
    expectOneLineError(diff(big, b), "size '32x32' (A) vs '64x64' (B)");
}

}  // namespace
