// SPDX-License-Identifier: Apache-2.0
// Engine profiles (docs/profiles.md): each output, decoded the way its consumer decodes it, must give the
// SH irradiance E(n) (or E/pi where the consumer folds in the Lambertian 1/pi) at random normals.
// Consumers reimplemented here, line by line from their sources:
// - Filament shaders/src/light_indirect.fs Irradiance_SphericalHarmonics (max(sum, 0));
// - Unity UnityCG.cginc ShadeSH9 = SHEvalLinearL0L1 + SHEvalLinearL2, fed by
//   GetShaderConstantsFromNormalizedSH;
// - Babylon.js harmonicsFunctions.fx computeEnvironmentIrradiance (the real package is run under
//   node in tests/js; here only the C++ side of the same decode).
// The oracle is sh.h's evalMatrices, itself cross-checked against an independent evaluation
// sum A_l L_i Y_i(n) written out below from the basis polynomials.
#include <probe/sh_profiles.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <locale>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_rng.h"
#include <nlohmann/json.hpp>

namespace probe {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kNormals = 100;
// Decoders run in double on numbers printed at round-trip precision: only summation rounding of
// ~10 terms of size <= max|E| remains (~1e-15 relative), so 1e-12 of max|E| catches any wrong
// sign, constant or index while never tripping on rounding.
constexpr double kRoundTripTol = 1e-12;

using Rng = probe::test::SplitMix64;

// Random radiance with a dominant L00 (6 +- 1 against |L_i| < 1), so E > 0 everywhere and the
// shaders' max(., 0) never clips; every coefficient differs so a swapped index shows.
ShCoeffs randomRadiance(uint64_t seed, int order = 2) {
    Rng rng{seed};
    ShCoeffs c = ShCoeffs::zero(order);
    for (int i = 0; i < shCoeffCount(order); ++i)
        for (int ch = 0; ch < 3; ++ch) c.rgb[i][ch] = (i == 0 ? 6.0 : 0.0) + rng.uniform();
    return c;
}

std::vector<glm::dvec3> randomNormals(uint64_t seed) {
    Rng rng{seed};
    std::vector<glm::dvec3> n;
    for (int k = 0; k < kNormals; ++k) {
        const double z = rng.uniform(), phi = kPi * rng.uniform(), r = std::sqrt(1.0 - z * z);
        n.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
    return n;
}

// Independent oracle: E(n) = sum A_l L_i Y_i(n), with the basis written out from
// docs/conventions.md#spherical-harmonics.
glm::dvec3 irradianceDirect(const ShCoeffs& L, const glm::dvec3& n) {
    const double x = n.x, y = n.y, z = n.z;
    const double y_i[9] = {0.5 / std::sqrt(kPi),
                           std::sqrt(3.0 / (4.0 * kPi)) * y,
                           std::sqrt(3.0 / (4.0 * kPi)) * z,
                           std::sqrt(3.0 / (4.0 * kPi)) * x,
                           std::sqrt(15.0 / (4.0 * kPi)) * x * y,
                           std::sqrt(15.0 / (4.0 * kPi)) * y * z,
                           std::sqrt(5.0 / (16.0 * kPi)) * (3.0 * z * z - 1.0),
                           std::sqrt(15.0 / (4.0 * kPi)) * x * z,
                           std::sqrt(15.0 / (16.0 * kPi)) * (x * x - y * y)};
    const double a[9] = {kPi, 2 * kPi / 3, 2 * kPi / 3, 2 * kPi / 3, kPi / 4, kPi / 4, kPi / 4, kPi / 4, kPi / 4};
    glm::dvec3 e(0.0);
    for (int i = 0; i < 9; ++i) e += a[i] * L.rgb[i] * y_i[i];
    return e;
}

double maxAbs(const std::vector<glm::dvec3>& v) {
    double m = 0.0;
    for (const auto& e : v) m = std::max({m, std::abs(e.r), std::abs(e.g), std::abs(e.b)});
    return m;
}

double maxDiff(const glm::dvec3& a, const glm::dvec3& b) {
    return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

// For RecordProperty: the measured error, in the XML/JSON test report.
std::string sci(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", v);
    return buf;
}

double parseNumber(const std::string& s) {
    double v = 0.0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    EXPECT_TRUE(r.ec == std::errc() && r.ptr == s.data() + s.size()) << "not a number: " << s;
    return v;
}

glm::dvec3 rgbOf(const nlohmann::json& a) {
    return {a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>()};
}

// The oracle, checked once per set against the independent evaluation.
struct Expected {
    std::vector<glm::dvec3> normals, e;
    double max_e = 0.0;
};
Expected expectedIrradiance(const ShCoeffs& L, uint64_t seed) {
    Expected x;
    x.normals = randomNormals(seed);
    const IrradianceMatrices m = irradianceMatrices(L);
    for (const auto& n : x.normals) {
        x.e.push_back(evalMatrices(m, n));
        EXPECT_LE(maxDiff(x.e.back(), irradianceDirect(L, n)), kRoundTripTol * 10.0) << "oracles disagree";
    }
    x.max_e = maxAbs(x.e);
    return x;
}

// ---------------------------------------------------------------------------------------------
// Consumers

// Filament sh.txt: 9 lines "(r, g, b); // L<l><m>, irradiance, pre-scaled base".
std::array<glm::dvec3, 9> parseFilament(const std::string& text) {
    static const char* names[9] = {"L00", "L1-1", "L10", "L11", "L2-2", "L2-1", "L20", "L21", "L22"};
    const std::regex line_re(R"(^\(([^,]+), ([^,]+), ([^)]+)\); // (\S+), irradiance, pre-scaled base$)");
    std::array<glm::dvec3, 9> sh{};
    std::istringstream in(text);
    std::string line;
    int i = 0;
    while (std::getline(in, line)) {
        std::smatch m;
        EXPECT_TRUE(std::regex_match(line, m, line_re)) << "line " << i << ": " << line;
        if (i >= 9 || m.size() != 5) return sh;
        EXPECT_EQ(m[4].str(), names[i]);
        sh[i] = {parseNumber(m[1]), parseNumber(m[2]), parseNumber(m[3])};
        ++i;
    }
    EXPECT_EQ(i, 9);
    return sh;
}

// Filament's Irradiance_SphericalHarmonics (light_indirect.fs), SPHERICAL_HARMONICS_BANDS = 3.
glm::dvec3 filamentIrradianceSh(const std::array<glm::dvec3, 9>& sh, const glm::dvec3& n) {
    return glm::max(sh[0] + sh[1] * (n.y) + sh[2] * (n.z) + sh[3] * (n.x) + sh[4] * (n.y * n.x) + sh[5] * (n.y * n.z) +
                        sh[6] * (3.0 * n.z * n.z - 1.0) + sh[7] * (n.z * n.x) + sh[8] * (n.x * n.x - n.y * n.y),
                    glm::dvec3(0.0));
}

// Unity: the seven float4 shader constants.
struct UnityConstants {
    glm::dvec4 shar, shag, shab, shbr, shbg, shbb, shc;
};
UnityConstants unityConstantsFromJson(const nlohmann::json& d) {
    auto v4 = [&](const char* k) {
        const auto& a = d.at(k);
        EXPECT_EQ(a.size(), 4u) << k;
        return glm::dvec4(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>(), a.at(3).get<double>());
    };
    return {v4("SHAr"), v4("SHAg"), v4("SHAb"), v4("SHBr"), v4("SHBg"), v4("SHBb"), v4("SHC")};
}

// Unity's GetShaderConstantsFromNormalizedSH(SphericalHarmonicsL2, Vector4[7]) (SRP, and the
// engine's SHConstantCache): sh[channel][coefficient] -> SHAr..SHC.
UnityConstants unityGetShaderConstantsFromNormalizedSH(const double sh[3][9]) {
    glm::dvec4 out[7];
    for (int c = 0; c < 3; ++c) {
        out[c] = {sh[c][3], sh[c][1], sh[c][2], sh[c][0] - sh[c][6]};
        out[c + 3] = {sh[c][4], sh[c][5], sh[c][6] * 3.0, sh[c][7]};
    }
    out[6] = {sh[0][8], sh[1][8], sh[2][8], 1.0};
    return {out[0], out[1], out[2], out[3], out[4], out[5], out[6]};
}

// UnityCG.cginc: SHEvalLinearL0L1 + SHEvalLinearL2 (ShadeSH9 in linear colour space).
glm::dvec3 unityShadeSH9(const UnityConstants& u, const glm::dvec4& normal) {
    glm::dvec3 x;
    x.r = glm::dot(u.shar, normal);
    x.g = glm::dot(u.shag, normal);
    x.b = glm::dot(u.shab, normal);
    glm::dvec3 x1;
    const glm::dvec4 vB = glm::dvec4(normal.x, normal.y, normal.z, normal.z) *
                          glm::dvec4(normal.y, normal.z, normal.z, normal.x);  // normal.xyzz * normal.yzzx
    x1.r = glm::dot(u.shbr, vB);
    x1.g = glm::dot(u.shbg, vB);
    x1.b = glm::dot(u.shbb, vB);
    const double vC = normal.x * normal.x - normal.y * normal.y;
    const glm::dvec3 x2 = glm::dvec3(u.shc) * vC;
    return x + x1 + x2;
}

// Babylon.js: FromArray -> (convertIrradianceToLambertianRadiance) -> preScaleForRendering, then
// computeEnvironmentIrradiance (SPHERICAL_HARMONICS branch of harmonicsFunctions.fx).
glm::dvec3 babylonIrradiance(const std::array<glm::dvec3, 9>& data, bool lambertian_from_irradiance,
                             const glm::dvec3& n) {
    const double k[9] = {std::sqrt(1 / (4 * kPi)),  -std::sqrt(3 / (4 * kPi)),  std::sqrt(3 / (4 * kPi)),
                         -std::sqrt(3 / (4 * kPi)), std::sqrt(15 / (4 * kPi)),  -std::sqrt(15 / (4 * kPi)),
                         std::sqrt(5 / (16 * kPi)), -std::sqrt(15 / (4 * kPi)), std::sqrt(15 / (16 * kPi))};
    std::array<glm::dvec3, 9> l{};
    for (int i = 0; i < 9; ++i) l[i] = data[i] * (lambertian_from_irradiance ? 1.0 / kPi : 1.0) * k[i];
    return l[0] + l[1] * (n.y) + l[2] * (n.z) + l[3] * (n.x) + l[4] * (n.y * n.x) + l[5] * (n.y * n.z) +
           l[6] * ((3.0 * n.z * n.z) - 1.0) + l[7] * (n.z * n.x) + l[8] * (n.x * n.x - (n.y * n.y));
}

std::array<glm::dvec3, 9> nineRgb(const nlohmann::json& a) {
    EXPECT_EQ(a.size(), 9u);
    std::array<glm::dvec3, 9> out{};
    for (int i = 0; i < 9 && i < static_cast<int>(a.size()); ++i) {
        EXPECT_EQ(a.at(i).size(), 3u);
        out[i] = rgbOf(a.at(i));
    }
    return out;
}

std::string render(ShProfile p, const ShCoeffs& L, UnityFrame f = UnityFrame::GltfImport) {
    Result<std::string> r = renderShProfile(p, L, f);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? r.value() : std::string();
}

// ---------------------------------------------------------------------------------------------

// q v q* for a unit quaternion (x, y, z, w), written out (not glm's, which the code does not use either).
glm::dvec3 rotateByQuat(const glm::dvec4& q, const glm::dvec3& v) {
    const glm::dvec3 u(q.x, q.y, q.z);
    return 2.0 * glm::dot(u, v) * u + (q.w * q.w - glm::dot(u, u)) * v + 2.0 * q.w * glm::cross(u, v);
}

// docs/profiles.md#the-sun: each engine's light points where the sun's light travels, in its frame.
TEST(ShProfiles, SunInEachEnginesForm) {
    for (const glm::dvec3& to :
         {glm::dvec3(0.3, 0.8, -0.52), glm::dvec3(0, 0, 1), glm::dvec3(0, 0, -1), glm::dvec3(-0.6, 0.0, 0.8)}) {
        Sun sun;
        sun.to_sun = glm::normalize(to);
        sun.illuminance = glm::dvec3(2.0, 4.0, 1.0);
        const glm::dvec3 d = sun.direction();
        auto v3 = [](const nlohmann::ordered_json& a) { return glm::dvec3(a[0], a[1], a[2]); };
        auto v4 = [](const nlohmann::ordered_json& a) { return glm::dvec4(a[0], a[1], a[2], a[3]); };

        Result<nlohmann::ordered_json> g = shProfileSun(ShProfile::Gltf, sun);
        ASSERT_TRUE(g);
        const glm::dvec4 q = v4((*g)["node"]["rotation"]);
        EXPECT_NEAR(glm::length(q), 1.0, 1e-15);
        EXPECT_LT(glm::length(rotateByQuat(q, glm::dvec3(0, 0, -1)) - d), 1e-15);
        EXPECT_EQ((*g)["KHR_lights_punctual"]["lights"][0]["intensity"], 4.0);
        EXPECT_EQ(v3((*g)["KHR_lights_punctual"]["lights"][0]["color"]), glm::dvec3(0.5, 1.0, 0.25));

        Result<nlohmann::ordered_json> t = shProfileSun(ShProfile::ThreeJs, sun);
        ASSERT_TRUE(t);
        EXPECT_EQ(v3((*t)["position"]), sun.to_sun);
        Result<nlohmann::ordered_json> b = shProfileSun(ShProfile::Babylon, sun);
        ASSERT_TRUE(b);
        EXPECT_EQ(v3((*b)["direction"]), glm::dvec3(-d.x, d.y, d.z));
        for (UnityFrame f : {UnityFrame::GltfImport, UnityFrame::Skybox}) {
            Result<nlohmann::ordered_json> u = shProfileSun(ShProfile::Unity, sun, f);
            ASSERT_TRUE(u);
            const glm::dvec3 fw = f == UnityFrame::Skybox ? glm::dvec3(d.x, d.y, -d.z) : glm::dvec3(-d.x, d.y, d.z);
            EXPECT_EQ(v3((*u)["forward"]), fw);
            EXPECT_LT(glm::length(rotateByQuat(v4((*u)["rotation"]), glm::dvec3(0, 0, 1)) - fw), 1e-15);
        }
    }
    Sun sun;
    for (ShProfile p : {ShProfile::Json, ShProfile::Filament, ShProfile::Glsl, ShProfile::Hlsl})
        EXPECT_EQ(shProfileSun(p, sun).error().code, ErrorCode::InvalidArgument);
}

TEST(ShProfiles, NamesRoundTrip) {
    const char* names[] = {"json", "threejs", "gltf", "babylon", "filament", "unity", "glsl", "hlsl"};
    for (const char* n : names) {
        const auto p = parseShProfile(n);
        ASSERT_TRUE(p.has_value()) << n;
        EXPECT_EQ(shProfileName(*p), n);
    }
    EXPECT_FALSE(parseShProfile("JSON").has_value());
    EXPECT_FALSE(parseShProfile("three").has_value());
    EXPECT_FALSE(parseShProfile("").has_value());
    EXPECT_EQ(parseUnityFrame("gltf-import"), UnityFrame::GltfImport);
    EXPECT_EQ(parseUnityFrame("skybox"), UnityFrame::Skybox);
    EXPECT_FALSE(parseUnityFrame("gltf").has_value());
    EXPECT_EQ(unityFrameName(UnityFrame::Skybox), "skybox");
    EXPECT_EQ(unityFrameName(UnityFrame::GltfImport), "gltf-import");
}

TEST(ShProfiles, JsonProfilesAreAllButFilamentGlslHlsl) {
    EXPECT_TRUE(shProfileIsJson(ShProfile::Json));
    EXPECT_TRUE(shProfileIsJson(ShProfile::ThreeJs));
    EXPECT_TRUE(shProfileIsJson(ShProfile::Gltf));
    EXPECT_TRUE(shProfileIsJson(ShProfile::Babylon));
    EXPECT_TRUE(shProfileIsJson(ShProfile::Unity));
    EXPECT_FALSE(shProfileIsJson(ShProfile::Filament));
    EXPECT_FALSE(shProfileIsJson(ShProfile::Glsl));
    EXPECT_FALSE(shProfileIsJson(ShProfile::Hlsl));
}

// The numbers printed in the table of docs/profiles.md (6-digit roundings for filament, exact for gltf).
TEST(ShProfiles, FactorsMatchSpecTable) {
    constexpr double kSixDigits = 5e-7;  // the table's filament column is rounded to 6 digits
    constexpr double kExact = 1e-15;
    const auto gltf = shProfileFactors(ShProfile::Gltf, UnityFrame::GltfImport);
    const double gltf_spec[9] = {kPi,      -2 * kPi / 3, 2 * kPi / 3, -2 * kPi / 3, kPi / 4,
                                 -kPi / 4, kPi / 4,      -kPi / 4,    kPi / 4};
    const auto fil = shProfileFactors(ShProfile::Filament, UnityFrame::GltfImport);
    const double fil_spec[9] = {.282095, .325735, .325735, .325735, .273137, .273137, .078848, .273137, .136569};
    const auto three = shProfileFactors(ShProfile::ThreeJs, UnityFrame::GltfImport);
    const auto bab = shProfileFactors(ShProfile::Babylon, UnityFrame::GltfImport);
    const auto u_imp = shProfileFactors(ShProfile::Unity, UnityFrame::GltfImport);
    const auto u_sky = shProfileFactors(ShProfile::Unity, UnityFrame::Skybox);
    const double cs[9] = {1, -1, 1, -1, 1, -1, 1, -1, 1};
    const double mx[9] = {1, 1, 1, -1, -1, 1, 1, -1, 1};
    const double mz[9] = {1, 1, -1, 1, 1, -1, 1, -1, 1};
    for (int i = 0; i < 9; ++i) {
        EXPECT_NEAR(gltf[i], gltf_spec[i], kExact) << i;
        EXPECT_NEAR(fil[i], fil_spec[i], kSixDigits) << i;
        EXPECT_EQ(three[i], 1.0) << i;
        EXPECT_NEAR(bab[i], gltf_spec[i] / kPi * mx[i], kExact) << i;
        EXPECT_NEAR(u_imp[i], fil[i] * mx[i], kExact) << i;
        EXPECT_NEAR(u_sky[i], fil[i] * mz[i], kExact) << i;
        (void)cs;
    }
}

TEST(ShProfiles, RefusesOrderBelowTwoAndNonFinite) {
    for (int order = 0; order < 2; ++order) {
        const ShCoeffs L = randomRadiance(1, order);
        const Result<std::string> r = renderShProfile(ShProfile::ThreeJs, L, UnityFrame::GltfImport);
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
        EXPECT_NE(r.error().message.find("needs SH order 2 or higher (got " + std::to_string(order) + ")"),
                  std::string::npos)
            << r.error().message;
        EXPECT_FALSE(shProfileData(ShProfile::ThreeJs, L, UnityFrame::GltfImport).ok());
    }
    ShCoeffs bad = randomRadiance(2);
    bad.rgb[5].g = std::nan("");
    EXPECT_FALSE(renderShProfile(ShProfile::Filament, bad, UnityFrame::GltfImport).ok());
    ShCoeffs short_set = randomRadiance(3);
    short_set.rgb.resize(4);
    EXPECT_FALSE(renderShProfile(ShProfile::Gltf, short_set, UnityFrame::GltfImport).ok());
}

// Bands above 2 are ignored: an order-4 set renders exactly like its bands 0..2.
TEST(ShProfiles, HigherBandsIgnored) {
    const ShCoeffs high = randomRadiance(4, 4);
    ShCoeffs low = ShCoeffs::zero(2);
    for (int i = 0; i < 9; ++i) low.rgb[i] = high.rgb[i];
    for (const char* n : {"json", "threejs", "gltf", "babylon", "filament", "unity", "glsl", "hlsl"}) {
        const ShProfile p = *parseShProfile(n);
        EXPECT_EQ(render(p, high), render(p, low)) << n;
    }
}

TEST(ShProfiles, FilamentShTxtGivesIrradianceOverPi) {
    const ShCoeffs L = randomRadiance(10);
    const Expected x = expectedIrradiance(L, 11);
    const std::string text = render(ShProfile::Filament, L);
    const auto sh = parseFilament(text);
    double worst = 0.0;
    for (int k = 0; k < kNormals; ++k)
        worst = std::max(worst, maxDiff(filamentIrradianceSh(sh, x.normals[k]) * kPi, glm::max(x.e[k], 0.0)));
    EXPECT_LE(worst, kRoundTripTol * x.max_e) << text;
    RecordProperty("error_over_max_e", sci(worst / x.max_e));
}

// A wrong sign is visible: negating the printed L1-1 moves E by far more than the tolerance.
TEST(ShProfiles, FilamentCheckDetectsWrongSign) {
    const ShCoeffs L = randomRadiance(12);
    const Expected x = expectedIrradiance(L, 13);
    auto sh = parseFilament(render(ShProfile::Filament, L));
    sh[1] = -sh[1];
    double worst = 0.0;
    for (int k = 0; k < kNormals; ++k)
        worst = std::max(worst, maxDiff(filamentIrradianceSh(sh, x.normals[k]) * kPi, x.e[k]));
    EXPECT_GT(worst, 1e3 * kRoundTripTol * x.max_e);
}

void checkUnity(UnityFrame frame, uint64_t seed) {
    const ShCoeffs L = randomRadiance(seed);
    const Expected x = expectedIrradiance(L, seed + 1);
    const nlohmann::json d = nlohmann::json::parse(render(ShProfile::Unity, L, frame));
    // "sh" is SphericalHarmonicsL2 [rgb][i]; the constants must be Unity's own packing of it.
    const auto& sh_json = d.at("sh");
    ASSERT_EQ(sh_json.size(), 3u);
    double sh[3][9];
    for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(sh_json.at(c).size(), 9u);
        for (int i = 0; i < 9; ++i) sh[c][i] = sh_json.at(c).at(i).get<double>();
    }
    const UnityConstants u = unityConstantsFromJson(d);
    const UnityConstants packed = unityGetShaderConstantsFromNormalizedSH(sh);
    EXPECT_EQ(u.shar, packed.shar);
    EXPECT_EQ(u.shag, packed.shag);
    EXPECT_EQ(u.shab, packed.shab);
    EXPECT_EQ(u.shbr, packed.shbr);
    EXPECT_EQ(u.shbg, packed.shbg);
    EXPECT_EQ(u.shbb, packed.shbb);
    EXPECT_EQ(u.shc, packed.shc);
    // Unity's world normal of a glTF normal: gltf-import negates x, skybox negates z.
    double worst = 0.0;
    for (int k = 0; k < kNormals; ++k) {
        glm::dvec3 nu = x.normals[k];
        if (frame == UnityFrame::GltfImport)
            nu.x = -nu.x;
        else
            nu.z = -nu.z;
        worst = std::max(worst, maxDiff(unityShadeSH9(u, glm::dvec4(nu, 1.0)) * kPi, x.e[k]));
    }
    EXPECT_LE(worst, kRoundTripTol * x.max_e);
    ::testing::Test::RecordProperty("error_over_max_e", sci(worst / x.max_e));
}

TEST(ShProfiles, UnityShadeSH9GltfImportFrame) { checkUnity(UnityFrame::GltfImport, 20); }
TEST(ShProfiles, UnityShadeSH9SkyboxFrame) { checkUnity(UnityFrame::Skybox, 30); }

TEST(ShProfiles, ThreeJsIsCoefficientMajorRadiance) {
    const ShCoeffs L = randomRadiance(40);
    const nlohmann::json d = nlohmann::json::parse(render(ShProfile::ThreeJs, L));
    ASSERT_EQ(d.size(), 27u);
    for (int i = 0; i < 9; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(d.at(3 * i + c).get<double>(), L.rgb[i][c]) << i << c;  // f = 1, exact
}

TEST(ShProfiles, GltfReadByBabylonGivesIrradianceOverPi) {
    const ShCoeffs L = randomRadiance(50);
    const Expected x = expectedIrradiance(L, 51);
    const nlohmann::json d = nlohmann::json::parse(render(ShProfile::Gltf, L));
    EXPECT_EQ(d.at("intensity").get<double>(), 1.0);
    EXPECT_EQ(d.at("rotation"), nlohmann::json::parse("[0,0,0,1]"));
    const auto coeffs = nineRgb(d.at("irradianceCoefficients"));
    double worst = 0.0;
    for (int k = 0; k < kNormals; ++k)
        worst = std::max(worst, maxDiff(babylonIrradiance(coeffs, true, x.normals[k]) * kPi, x.e[k]));
    EXPECT_LE(worst, kRoundTripTol * x.max_e);
}

TEST(ShProfiles, BabylonLeftHandedPreScaledHarmonics) {
    const ShCoeffs L = randomRadiance(60);
    const Expected x = expectedIrradiance(L, 61);
    const auto coeffs = nineRgb(nlohmann::json::parse(render(ShProfile::Babylon, L)));
    double worst = 0.0;
    for (int k = 0; k < kNormals; ++k) {
        const glm::dvec3 nb(-x.normals[k].x, x.normals[k].y, x.normals[k].z);  // Babylon: glTF x negated
        worst = std::max(worst, maxDiff(babylonIrradiance(coeffs, false, nb) * kPi, x.e[k]));
    }
    EXPECT_LE(worst, kRoundTripTol * x.max_e);
}

TEST(ShProfiles, JsonProfileIsBareRadiance) {
    const ShCoeffs L = randomRadiance(70);
    const auto coeffs = nineRgb(nlohmann::json::parse(render(ShProfile::Json, L)));
    for (int i = 0; i < 9; ++i) EXPECT_EQ(coeffs[i], L.rgb[i]) << i;
}

// Numbers read back exactly (round-trip precision) and the text is pure ASCII with '.' decimals.
TEST(ShProfiles, NumbersRoundTripExactly) {
    ShCoeffs L = randomRadiance(80);
    L.rgb[3].r = 1e-300;  // tiny and exponent-form values must survive too
    L.rgb[4].g = -0.0;
    const auto sh = parseFilament(render(ShProfile::Filament, L));
    const auto f = shProfileFactors(ShProfile::Filament, UnityFrame::GltfImport);
    for (int i = 0; i < 9; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(sh[i][c], f[i] * L.rgb[i][c]) << i << c;
    const std::string glsl = render(ShProfile::Glsl, L);
    for (char ch : glsl) EXPECT_TRUE(static_cast<unsigned char>(ch) < 128) << "non-ASCII output";
}

// A global C++ locale with ',' decimals and '.' grouping (as de_DE has) must not leak into the
// text (shproject also pins the classic locale, but the library must not depend on that). The
// facet is built in code so the test does not need a system locale to be installed.
struct CommaDecimals : std::numpunct<char> {
    char do_decimal_point() const override { return ','; }
    char do_thousands_sep() const override { return '.'; }
    std::string do_grouping() const override { return "\3"; }
};

TEST(ShProfiles, LocaleIndependent) {
    const ShCoeffs L = randomRadiance(90);
    auto all = [&] {
        std::string s;
        for (const char* n : {"threejs", "gltf", "babylon", "filament", "unity", "glsl", "hlsl"})
            s += render(*parseShProfile(n), L);
        return s;
    };
    const std::string before = all();
    const std::locale old = std::locale::global(std::locale(std::locale::classic(), new CommaDecimals));
    const std::string after = all();
    std::locale::global(old);
    EXPECT_EQ(before, after);
}

// Structure of the shader snippets (their numbers are checked by compiling them as C++ against
// GLM in tests/profiles/shader_snippet_test.cpp).
TEST(ShProfiles, ShaderSnippetsDeclareTheFunction) {
    const ShCoeffs L = randomRadiance(100);
    const std::string glsl = render(ShProfile::Glsl, L);
    const std::string hlsl = render(ShProfile::Hlsl, L);
    EXPECT_NE(glsl.find("vec3 probeIrradiance(vec3 n) {"), std::string::npos) << glsl;
    EXPECT_NE(hlsl.find("float3 probeIrradiance(float3 n) {"), std::string::npos) << hlsl;
    EXPECT_EQ(glsl.find("float3"), std::string::npos);
    EXPECT_EQ(hlsl.find("mat4"), std::string::npos);
    // every literal is a float literal (GLSL ES forbids int -> float in some contexts)
    const std::regex int_literal(R"((^|[^\w.+-])[-+]?\d+(?![\w.]))");
    std::string body = glsl.substr(glsl.find('{'));
    std::smatch m;
    EXPECT_FALSE(std::regex_search(body, m, int_literal)) << "integer literal: " << m.str();
}

// docs/profiles.md#shader-names: the prefix renames the function and the three matrices and
// nothing else; a prefix that is not an identifier start is refused.
TEST(ShProfiles, ShaderPrefixRenamesEveryIdentifier) {
    const ShCoeffs L = randomRadiance(101);
    for (ShProfile p : {ShProfile::Glsl, ShProfile::Hlsl}) {
        const std::string plain = render(p, L);
        auto named = renderShProfile(p, L, UnityFrame::GltfImport, "sky_2");
        ASSERT_TRUE(named) << named.error().message;
        EXPECT_EQ(named->find("probe"), std::string::npos) << *named;
        std::string expect = plain;
        for (size_t at = expect.find("probe"); at != std::string::npos; at = expect.find("probe", at))
            expect.replace(at, 5, "sky_2");
        EXPECT_EQ(*named, expect);
    }
    for (const char* good : {"a", "_a", "sky_2", "A9", "probe"}) EXPECT_TRUE(isShaderPrefix(good)) << good;
    for (const char* bad : {"", "9a", "gl_a", "a__b", "__a", "a-b", "a b", "\xc3\xa9"})
        EXPECT_FALSE(isShaderPrefix(bad)) << bad;
    EXPECT_TRUE(isShaderPrefix(std::string(kMaxShaderPrefix, 'a')));
    EXPECT_FALSE(isShaderPrefix(std::string(kMaxShaderPrefix + 1, 'a')));
    auto r = renderShProfile(ShProfile::Glsl, L, UnityFrame::GltfImport, "gl_x");
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
    // JSON and text profiles without identifiers ignore the prefix
    EXPECT_TRUE(renderShProfile(ShProfile::Filament, L, UnityFrame::GltfImport, "gl_x"));
}

}  // namespace
}  // namespace probe
