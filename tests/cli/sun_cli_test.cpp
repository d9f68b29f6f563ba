// SPDX-License-Identifier: Apache-2.0
// The sun through the tools (docs/sun.md): shproject --extract-sun on the samples, the profiles'
// sun, shadowbake --sun-from against --sun, irradiance with the sun, and the error paths.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace probe::test {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
constexpr double kPi = std::numbers::pi;

std::string q(const std::string& s) { return "'" + s + "'"; }
std::string sample(const std::string& name) { return std::string(PROBE_TEST_DATA_DIR) + "/" + name; }

json extract(const std::string& map, const std::string& extra = "") {
    const RunResult r = run(tool("shproject") + " " + q(map) + " --extract-sun " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
}

double angleDeg(const json& a, const std::array<double, 3>& b) {
    double d = 0.0;
    for (int k = 0; k < 3; ++k) d += a[k].get<double>() * b[k];
    return std::acos(std::min(1.0, d)) * 180.0 / kPi;
}

// data_samples/README.md: a 1 degree sun of radiance (10000, 9500, 8500) at d(35, 20) over the sky;
// at normal incidence it gives (9.5696, 9.0911, 8.1342).
TEST(SunCli, ShprojectFindsTheSampleSun) {
    const std::array<double, 3> s{0.7697511, 0.5735764, 0.2801665};
    for (const char* name : {"sky_sun_latlong.exr", "sky_sun_hcross.exr", "sky_sun_latlong.hdr"}) {
        const json j = extract(sample(name));
        ASSERT_TRUE(j["sun"].is_object()) << name << ": " << j.dump();
        const json& sun = j["sun"];
        EXPECT_EQ(j["convention"]["radianceOf"], "residual");
        EXPECT_EQ(j["convention"]["sunThreshold"], 100.0);
        // 1.4 degree texels: the centroid of a 1 degree disc is known to about a tenth of a texel.
        EXPECT_LT(angleDeg(sun["to_sun"], s), 0.15) << name;
        for (int k = 0; k < 3; ++k)
            EXPECT_DOUBLE_EQ(sun["direction"][k].get<double>(), -sun["to_sun"][k].get<double>());
        const double want[3] = {9.5696, 9.0911, 8.1342};
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(sun["illuminance"][c].get<double>() / want[c], 1.0, 0.01) << name << " channel " << c;
        EXPECT_DOUBLE_EQ(sun["intensity"].get<double>(), sun["illuminance"][0].get<double>());
        EXPECT_DOUBLE_EQ(sun["color"][0].get<double>(), 1.0);
        // The residual has lost the sun: L00 down by the sun's 9.5696 / (2 sqrt(pi)).
        const json full = json::parse(run(tool("shproject") + " " + q(sample(name))).out);
        EXPECT_NEAR(full["radiance"][0][0].get<double>() - j["radiance"][0][0].get<double>(),
                    9.5696 / (2.0 * std::sqrt(kPi)), 0.01 * 9.5696 / (2.0 * std::sqrt(kPi)))
            << name;
    }
}

TEST(SunCli, MapsWithoutSunGiveNull) {
    for (const char* name : {"furnace_latlong.exr", "furnace_hcross.exr", "studio_latlong.exr", "studio_vcross.exr"}) {
        const json j = extract(sample(name));
        EXPECT_TRUE(j["sun"].is_null()) << name;
        EXPECT_TRUE(j["sunReason"].is_string()) << name;
        EXPECT_EQ(j["convention"]["radianceOf"], "map");
        const json plain = json::parse(run(tool("shproject") + " " + q(sample(name))).out);
        EXPECT_EQ(j["radiance"], plain["radiance"]) << name;  // nothing else changes
    }
}

// glTF: a KHR_lights_punctual directional light, and the node rotation that turns its -Z onto
// the sun's direction.
TEST(SunCli, GltfProfileAimsADirectionalLight) {
    const json j = extract(sample("sky_sun_latlong.exr"));
    const json g = extract(sample("sky_sun_latlong.exr"), "--format gltf");
    const json& light = g["sun"]["KHR_lights_punctual"]["lights"][0];
    EXPECT_EQ(light["type"], "directional");
    EXPECT_EQ(light["intensity"], j["sun"]["intensity"]);
    EXPECT_EQ(light["color"], j["sun"]["color"]);
    const json& r = g["sun"]["node"]["rotation"];
    const double x = r[0], y = r[1], z = r[2], w = r[3];
    // q (0, 0, -1) q*: minus the third column of the rotation matrix.
    const double d[3] = {-(2 * (x * z + w * y)), -(2 * (y * z - w * x)), -(1 - 2 * (x * x + y * y))};
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(d[k], j["sun"]["direction"][k].get<double>(), 1e-12);
    EXPECT_EQ(g["sun"]["node"]["extensions"]["KHR_lights_punctual"]["light"], 0);
    // Text profiles have no place for it.
    const RunResult t =
        run(tool("shproject") + " " + q(sample("sky_sun_latlong.exr")) + " --extract-sun --format glsl");
    EXPECT_EQ(t.exit_code, 1);
    EXPECT_EQ(lineCount(t.err), 1) << t.err;
}

TEST(SunCli, ShadowbakeSunFromEqualsSun) {
    const std::string d = scratchDir("sun_sbake");
    const json j = extract(sample("sky_sun_latlong.exr"));
    { std::ofstream(d + "/sky.json") << j.dump(); }
    const std::string scene = sample("ground_box_sun.gltf");
    char dir[128];
    std::snprintf(dir, sizeof dir, "%.17g,%.17g,%.17g", j["sun"]["direction"][0].get<double>(),
                  j["sun"]["direction"][1].get<double>(), j["sun"]["direction"][2].get<double>());
    fs::create_directories(d + "/a");
    fs::create_directories(d + "/b");
    RunResult a = run(tool("shadowbake") + " " + q(scene) + " --size 64 -q --sun-from " + q(d + "/sky.json") + " -o " +
                      q(d + "/a/s"));
    RunResult b = run(tool("shadowbake") + " " + q(scene) + " --size 64 -q --sun " + dir + " -o " + q(d + "/b/s"));
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_EQ(b.exit_code, 0) << b.err;
    const json sa = json::parse(slurp(d + "/a/s.json")), sb = json::parse(slurp(d + "/b/s.json"));
    ASSERT_EQ(sa["lights"].size(), 1u);
    EXPECT_EQ(sa["lights"][0]["maps"], sb["lights"][0]["maps"]);
    const std::string file = sa["lights"][0]["maps"][0]["file"];
    EXPECT_EQ(slurp(d + "/a/" + file), slurp(d + "/b/" + file));
    EXPECT_EQ(sa["lights"][0]["intensity"], j["sun"]["intensity"]);
    EXPECT_EQ(sa["lights"][0]["color"], j["sun"]["color"]);
    EXPECT_EQ(sb["lights"][0]["intensity"], 1.0);

    // --intensity and --color for command-line lights.
    fs::create_directories(d + "/c");
    RunResult c = run(tool("shadowbake") + " " + q(scene) +
                      " --size 16 -q --point 0,3,0 --intensity 40 --color 1,0.5,0.25 -o " + q(d + "/c/s"));
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const json sc = json::parse(slurp(d + "/c/s.json"));
    EXPECT_EQ(sc["lights"][0]["intensity"], 40.0);
    EXPECT_EQ(sc["lights"][0]["color"], json::parse("[1.0, 0.5, 0.25]"));
}

TEST(SunCli, ShadowbakeRefusesBadOrSunlessJson) {
    const std::string d = scratchDir("sun_sbake_bad");
    const json none = extract(sample("furnace_latlong.exr"));
    std::ofstream(d + "/none.json") << none.dump();
    const json plain = json::parse(run(tool("shproject") + " " + q(sample("sky_sun_latlong.exr"))).out);
    std::ofstream(d + "/plain.json") << plain.dump();
    std::ofstream(d + "/broken.json") << "{\"sun\": {\"to_sun\": [1, 1, 0], \"illuminance\": [1, 1, 1], "
                                         "\"angular_radius_deg\": 1}}";
    std::ofstream(d + "/garbage.json") << "not json";
    fs::create_directories(d + "/out");
    for (const char* f : {"none.json", "plain.json", "broken.json", "garbage.json", "missing.json"}) {
        RunResult r = run(tool("shadowbake") + " " + q(sample("ground_box_sun.gltf")) + " --size 16 --sun-from " +
                          q(d + "/" + f) + " -o " + q(d + "/out/s"));
        EXPECT_EQ(r.exit_code, 2) << f << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
        EXPECT_EQ(countFiles(d + "/out"), 0);
    }
    RunResult u =
        run(tool("shadowbake") + " " + q(sample("ground_box_sun.gltf")) + " --intensity 2 -o " + q(d + "/out/s"));
    EXPECT_EQ(u.exit_code, 1) << u.err;
}

double lumL2(const std::string& report) {
    return json::parse(slurp(report))["errors"]["luminance"]["rel_l2"].get<double>();
}

// docs/sun.md#error-table: SH + sun against the exact method, on the sample sky.
TEST(SunCli, IrradianceShPlusSunBeatsShAlone) {
    const std::string d = scratchDir("sun_irr");
    const std::string map = sample("sky_sun_latlong.exr");
    RunResult a = run(tool("irradiance") + " " + q(map) + " --compare -q --report " + q(d + "/a.json"));
    RunResult b = run(tool("irradiance") + " " + q(map) + " --compare -q --extract-sun --report " + q(d + "/b.json"));
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_LT(lumL2(d + "/b.json") * 3.0, lumL2(d + "/a.json"));
    EXPECT_EQ(json::parse(slurp(d + "/b.json"))["a"]["sun"], true);

    // --sh with shproject's document gives the map --extract-sun gives (the JSON round trip aside).
    std::ofstream(d + "/sky.json") << run(tool("shproject") + " " + q(map) + " --extract-sun").out;
    RunResult x = run(tool("irradiance") + " --sh " + q(d + "/sky.json") + " -q -o " + q(d + "/x.exr"));
    RunResult y = run(tool("irradiance") + " " + q(map) + " --extract-sun -q -o " + q(d + "/y.exr"));
    ASSERT_EQ(x.exit_code, 0) << x.err;
    ASSERT_EQ(y.exit_code, 0) << y.err;
    RunResult c = run(tool("irradiance") + " --compare " + q(d + "/x.exr") + " " + q(d + "/y.exr") + " -q --report " +
                      q(d + "/c.json"));
    ASSERT_EQ(c.exit_code, 0) << c.err;
    EXPECT_LT(json::parse(slurp(d + "/c.json"))["errors"]["luminance"]["max_rel_to_max"].get<double>(), 1e-6);

    // Usage errors: the sun options need --extract-sun; --extract-sun does not go with --sh.
    EXPECT_EQ(run(tool("shproject") + " " + q(map) + " --sun-threshold 50").exit_code, 1);
    EXPECT_EQ(
        run(tool("irradiance") + " --sh " + q(d + "/sky.json") + " --extract-sun -o " + q(d + "/z.exr")).exit_code, 1);
}

}  // namespace
}  // namespace probe::test
