// SPDX-License-Identifier: Apache-2.0
// Tests of color.h against published matrices and the closed-form sRGB curve.
#include <probe/color.h>

#include "image/ocio_api.h"
#include "core/plugin_loader.h"
#include "core/plugin_loader_test_util.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <probe/env_input.h>
#include <probe/image_io.h>

namespace probe {
namespace {

// Published matrices are given to 6-10 decimals (rounding <= 5e-7) and OCIO processes in
// float32 (~1e-7 on values of order 1); measured deviations are <= 4.6e-7.
constexpr double kPublishedMatrixTol = 2e-6;
// float32 processing of a few matrix/curve steps on values of order 1 stays well below this.
constexpr double kRoundTripTol = 1e-6;
// Single-precision evaluation of the closed-form sRGB curve.
constexpr double kCurveTol = 1e-6;

// Keeps $OCIO unset (or set to `value`) for the scope of a test, then restores it.
class ScopedOcioEnv {
public:
    explicit ScopedOcioEnv(const char* value) {
        if (const char* old = std::getenv("OCIO")) m_old = old;
        if (value) {
            setenv("OCIO", value, 1);
        } else {
            unsetenv("OCIO");
        }
    }
    ~ScopedOcioEnv() {
        if (m_old) {
            setenv("OCIO", m_old->c_str(), 1);
        } else {
            unsetenv("OCIO");
        }
    }
    ScopedOcioEnv(const ScopedOcioEnv&) = delete;
    ScopedOcioEnv& operator=(const ScopedOcioEnv&) = delete;

private:
    std::optional<std::string> m_old;
};

std::array<float, 3> convert(const std::string& from, const std::string& to, std::array<float, 3> rgb) {
    auto conv = makeColorConverter(from, to);
    EXPECT_TRUE(conv.ok()) << (conv.ok() ? "" : conv.error().message);
    if (conv.ok()) (*conv)->apply(rgb.data(), 1);
    return rgb;
}

// Checks that `from` -> `to` maps the unit vectors to the columns of `m` (row-major 3x3).
void expectMatrix(const std::string& from, const std::string& to, const double (&m)[3][3], double tol) {
    for (int c = 0; c < 3; ++c) {
        std::array<float, 3> e{0.f, 0.f, 0.f};
        e[c] = 1.f;
        const auto out = convert(from, to, e);
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(out[r], m[r][c], tol) << from << " -> " << to << " column " << c;
    }
}

std::string readFile(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream os;
    os << f.rdbuf();
    return os.str();
}

const std::string kCommittedConfig = std::string(PROBE_TEST_DATA_DIR) + "/../tests/ocio/config.ocio";

TEST(ColorConfig, HasTheRequiredSpaces) {
    const auto names = builtinColorSpaces();
    for (const char* n : {"ACEScg", "ACES2065-1", "lin_rec709", "lin_p3d65", "srgb_texture", "raw"}) {
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    }
}

TEST(ColorConfig, CommittedFileEqualsBuiltinConfigText) {
    // tests/ocio/config.ocio is what ociocheck validates in ctest; regenerate it from
    // builtinConfigText() when the config changes.
    const std::string text = builtinConfigText();
    ASSERT_FALSE(text.empty());
    EXPECT_NE(text.find("ocio_profile_version: 2"), std::string::npos);
    EXPECT_EQ(readFile(kCommittedConfig), text) << kCommittedConfig << " is stale";
}

TEST(ColorConvert, Rec709ToAcesCgMatchesPublishedMatrix) {
    ScopedOcioEnv env(nullptr);
    // Linear Rec.709 -> ACES AP1 (Bradford D65 -> ACES white), as published with the ACES
    // reference configs (e.g. the ACES 1.x OCIO config's Utility - Linear - sRGB).
    const double m[3][3] = {
        {0.613097, 0.339523, 0.047379}, {0.070194, 0.916354, 0.013452}, {0.020616, 0.109570, 0.869815}};
    expectMatrix("lin_rec709", "ACEScg", m, kPublishedMatrixTol);
}

TEST(ColorConvert, AcesCgToAces2065MatchesPublishedMatrix) {
    ScopedOcioEnv env(nullptr);
    // AP1 -> AP0 from ACES TB-2014-004 / the ACES CTL (AP1_2_AP0_MAT).
    const double m[3][3] = {{0.6954522414, 0.1406786965, 0.1638690622},
                            {0.0447945634, 0.8596711185, 0.0955343182},
                            {-0.0055258826, 0.0040252103, 1.0015006723}};
    expectMatrix("ACEScg", "ACES2065-1", m, kPublishedMatrixTol);
}

TEST(ColorConvert, P3D65ToRec709MatchesPublishedMatrix) {
    ScopedOcioEnv env(nullptr);
    // Both have a D65 white, so the Bradford steps through ACES2065-1 must cancel and leave the
    // plain primaries matrix (SMPTE EG 432-1 primaries, e.g. as tabulated by colour-science).
    const double m[3][3] = {
        {1.2249401, -0.2249404, 0.0}, {-0.0420569, 1.0420571, 0.0}, {-0.0196376, -0.0786361, 1.0982735}};
    expectMatrix("lin_p3d65", "lin_rec709", m, kPublishedMatrixTol);
}

TEST(ColorConvert, SrgbTextureDecodeIsThePiecewiseCurve) {
    ScopedOcioEnv env(nullptr);
    // IEC 61966-2-1: ((v + 0.055)/1.055)^2.4 above the break, v/12.92 below it.
    const double above = std::pow((0.5 + 0.055) / 1.055, 2.4);
    EXPECT_NEAR(above, 0.214041, 1e-6);  // the value everyone quotes
    const auto out = convert("srgb_texture", "lin_rec709", {0.5f, 0.02f, 1.0f});
    EXPECT_NEAR(out[0], above, kCurveTol);
    EXPECT_NEAR(out[1], 0.02 / 12.92, kCurveTol);
    EXPECT_NEAR(out[2], 1.0, kCurveTol);
    // A neutral stays neutral in ACEScg (white maps to white under Bradford adaptation).
    const auto cg = convert("srgb_texture", "ACEScg", {0.5f, 0.5f, 0.5f});
    for (float v : cg) EXPECT_NEAR(v, above, kPublishedMatrixTol);
}

TEST(ColorConvert, RoundTripsAreExact) {
    ScopedOcioEnv env(nullptr);
    // ACEScct is left out: its log encoding spans ~2^16 in linear, so float32 matrix mixing of a
    // bright channel into a dark one legitimately moves it by >1e-6 (tested on its own below).
    const std::vector<std::string> spaces = {"ACEScg", "ACES2065-1", "lin_rec709", "lin_p3d65", "srgb_texture"};
    std::mt19937 rng(12345);
    std::uniform_real_distribution<float> dist(0.0f, 1.0f);
    std::vector<float> original(3 * 64);
    for (float& v : original) v = dist(rng);
    for (const auto& a : spaces) {
        for (const auto& b : spaces) {
            auto ab = makeColorConverter(a, b);
            auto ba = makeColorConverter(b, a);
            ASSERT_TRUE(ab.ok() && ba.ok()) << a << " " << b;
            std::vector<float> v = original;
            (*ab)->apply(v.data(), 64);
            (*ba)->apply(v.data(), 64);
            for (size_t i = 0; i < v.size(); ++i) {
                ASSERT_NEAR(v[i], original[i], kRoundTripTol) << a << " -> " << b << " -> " << a << " at " << i;
            }
        }
    }
}

TEST(ColorConvert, AcesCctCurve) {
    ScopedOcioEnv env(nullptr);
    // ACES S-2016-001: linear 0.18 encodes to (log2(0.18) + 9.72) / 17.52 = 0.4135884; below
    // the break (linear 0.0078125) the toe is 10.5402377416545 x + 0.0729055341958355.
    const double mid = (std::log2(0.18) + 9.72) / 17.52;
    EXPECT_NEAR(mid, 0.4135884, 1e-7);
    const double toe = 10.5402377416545 * 0.001 + 0.0729055341958355;
    const auto out = convert("ACEScg", "ACEScct", {0.18f, 0.001f, 1.0f});
    EXPECT_NEAR(out[0], mid, kCurveTol);
    EXPECT_NEAR(out[1], toe, kCurveTol);
    EXPECT_NEAR(out[2], 9.72 / 17.52, kCurveTol);
    // Same primaries: a pure curve, so the round trip is exact to float rounding.
    std::vector<float> v;
    for (int i = 0; i <= 100; ++i) v.push_back(static_cast<float>(i) / 100.0f);
    const std::vector<float> original = v;
    auto fwd = makeColorConverter("ACEScct", "ACEScg");
    auto inv = makeColorConverter("ACEScg", "ACEScct");
    ASSERT_TRUE(fwd.ok() && inv.ok());
    (*fwd)->apply(v.data(), static_cast<long long>(v.size() / 3));
    (*inv)->apply(v.data(), static_cast<long long>(v.size() / 3));
    for (size_t i = 0; i + 2 < v.size(); ++i) EXPECT_NEAR(v[i], original[i], kRoundTripTol) << i;
}

TEST(ColorConvert, IdentityAndRaw) {
    ScopedOcioEnv env(nullptr);
    auto same = makeColorConverter("lin_rec709", "lin_rec709");
    ASSERT_TRUE(same.ok());
    EXPECT_TRUE((*same)->isIdentity());
    auto raw = makeColorConverter("raw", "ACEScg");
    ASSERT_TRUE(raw.ok());
    EXPECT_TRUE((*raw)->isIdentity());
    auto real = makeColorConverter("lin_rec709", "ACEScg");
    ASSERT_TRUE(real.ok());
    EXPECT_FALSE((*real)->isIdentity());
    const auto out = convert("raw", "ACEScg", {0.25f, -3.0f, 7.0f});
    EXPECT_EQ(out[0], 0.25f);
    EXPECT_EQ(out[1], -3.0f);
    EXPECT_EQ(out[2], 7.0f);
}

TEST(ColorConvert, UnknownNameListsKnownNames) {
    ScopedOcioEnv env(nullptr);
    for (auto [from, to] : {std::pair<std::string, std::string>{"nope", "ACEScg"}, {"lin_rec709", "nope"}}) {
        auto conv = makeColorConverter(from, to);
        ASSERT_FALSE(conv.ok());
        EXPECT_EQ(conv.error().code, ErrorCode::InvalidArgument);
        EXPECT_NE(conv.error().message.find("'nope'"), std::string::npos) << conv.error().message;
        for (const auto& name : builtinColorSpaces()) {
            EXPECT_NE(conv.error().message.find(name), std::string::npos) << name << ": " << conv.error().message;
        }
    }
}

TEST(ColorConvert, ManyThreadsShareTheCache) {
    ScopedOcioEnv env(nullptr);
    const auto expected = convert("srgb_texture", "ACEScg", {0.1f, 0.5f, 0.9f});
    std::vector<std::array<float, 3>> results(8);
    std::vector<std::thread> threads;
    for (size_t t = 0; t < results.size(); ++t) {
        threads.emplace_back([&, t] {
            for (int k = 0; k < 50; ++k) {
                auto conv = makeColorConverter(k % 2 ? "srgb_texture" : "lin_p3d65", "ACEScg");
                std::array<float, 3> v{0.1f, 0.5f, 0.9f};
                if (conv.ok() && k % 2) {
                    (*conv)->apply(v.data(), 1);
                    results[t] = v;
                }
            }
        });
    }
    for (auto& th : threads) th.join();
    for (const auto& r : results) EXPECT_EQ(r, expected);  // same processor, bit-identical
}

// --- EXR chromaticities -------------------------------------------------------------------

constexpr std::array<float, 8> kRec709{0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
constexpr std::array<float, 8> kAp0{0.7347f, 0.2653f, 0.0f, 1.0f, 0.0001f, -0.0770f, 0.32168f, 0.33767f};
constexpr std::array<float, 8> kAp1{0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f};
constexpr std::array<float, 8> kP3D65{0.680f, 0.320f, 0.265f, 0.690f, 0.150f, 0.060f, 0.3127f, 0.3290f};

TEST(ColorChromaticities, NamedPrimariesAreRecognised) {
    EXPECT_EQ(colorspaceForChromaticities(kRec709), "lin_rec709");
    EXPECT_EQ(colorspaceForChromaticities(kAp0), "ACES2065-1");
    EXPECT_EQ(colorspaceForChromaticities(kAp1), "ACEScg");
    EXPECT_EQ(colorspaceForChromaticities(kP3D65), "");
    auto near = kAp1;
    near[3] += 0.00009f;  // within 1e-4
    EXPECT_EQ(colorspaceForChromaticities(near), "ACEScg");
    auto off = kAp1;
    off[3] += 0.0002f;
    EXPECT_EQ(colorspaceForChromaticities(off), "");
}

TEST(ColorChromaticities, NamedPrimariesUseTheNamedSpace) {
    ScopedOcioEnv env(nullptr);
    auto conv = makeChromaticitiesConverter(kAp0, "lin_rec709");
    ASSERT_TRUE(conv.ok());
    std::array<float, 3> v{0.3f, 0.6f, 0.9f};
    (*conv)->apply(v.data(), 1);
    EXPECT_EQ(v, convert("ACES2065-1", "lin_rec709", {0.3f, 0.6f, 0.9f}));
    auto same = makeChromaticitiesConverter(kRec709, "lin_rec709");
    ASSERT_TRUE(same.ok());
    EXPECT_TRUE((*same)->isIdentity());
}

TEST(ColorChromaticities, OtherPrimariesGoThroughXyz) {
    ScopedOcioEnv env(nullptr);
    // P3-D65 is not a named set for chromaticities, so this takes the RGB->XYZ matrix path; the
    // config's lin_p3d65 goes through ACES2065-1 and OCIO's Bradford builtins instead. The two
    // independent paths must agree.
    for (const char* to : {"lin_rec709", "ACEScg", "ACES2065-1"}) {
        auto conv = makeChromaticitiesConverter(kP3D65, to);
        ASSERT_TRUE(conv.ok()) << conv.error().message;
        EXPECT_FALSE((*conv)->isIdentity());
        for (int c = 0; c < 3; ++c) {
            std::array<float, 3> v{0.f, 0.f, 0.f};
            v[c] = 1.f;
            const auto ref = convert("lin_p3d65", to, v);
            (*conv)->apply(v.data(), 1);
            for (int r = 0; r < 3; ++r) EXPECT_NEAR(v[r], ref[r], kPublishedMatrixTol) << to << " " << c << r;
        }
    }
    // A perturbed AP1 (ACES white, so the matrix path applies our own Bradford ACES -> D65)
    // must stay close to OCIO's ACEScg: a 2e-4 shift of one primary moves the matrix by about
    // that much, so 1e-3 separates "Bradford right" from "no adaptation" (an error of ~3e-2).
    auto perturbed = kAp1;
    perturbed[3] += 0.0002f;
    ASSERT_EQ(colorspaceForChromaticities(perturbed), "");
    auto conv = makeChromaticitiesConverter(perturbed, "lin_rec709");
    ASSERT_TRUE(conv.ok());
    constexpr double kPerturbedTol = 1e-3;
    for (int c = 0; c < 3; ++c) {
        std::array<float, 3> v{0.f, 0.f, 0.f};
        v[c] = 1.f;
        const auto ref = convert("ACEScg", "lin_rec709", v);
        (*conv)->apply(v.data(), 1);
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(v[r], ref[r], kPerturbedTol) << c << r;
    }
}

TEST(ColorChromaticities, DegeneratePrimariesAreInvalid) {
    ScopedOcioEnv env(nullptr);
    std::array<float, 8> collinear{0.2f, 0.2f, 0.3f, 0.3f, 0.4f, 0.4f, 0.3127f, 0.3290f};
    auto conv = makeChromaticitiesConverter(collinear, "lin_rec709");
    ASSERT_FALSE(conv.ok());
    EXPECT_EQ(conv.error().code, ErrorCode::InputInvalid);
    std::array<float, 8> zero_y = kRec709;
    zero_y[7] = 0.0f;
    auto conv2 = makeChromaticitiesConverter(zero_y, "lin_rec709");
    ASSERT_FALSE(conv2.ok());
    EXPECT_EQ(conv2.error().code, ErrorCode::InputInvalid);
}

// --- $OCIO --------------------------------------------------------------------------------

TEST(ColorOcioEnv, CommittedConfigGivesTheSameResults) {
    std::array<float, 3> builtin_result;
    {
        ScopedOcioEnv env(nullptr);
        builtin_result = convert("srgb_texture", "ACEScg", {0.2f, 0.4f, 0.8f});
    }
    ScopedOcioEnv env(kCommittedConfig.c_str());
    const auto from_file = convert("srgb_texture", "ACEScg", {0.2f, 0.4f, 0.8f});
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(from_file[i], builtin_result[i], kRoundTripTol);
}

TEST(ColorOcioEnv, WinsOverTheBuiltinConfig) {
    // A config with one space only: the built-in names must then be unknown.
    const std::string path = std::string(PROBE_BUILD_DIR) + "/color_test_tiny.ocio";
    {
        std::ofstream f(path);
        f << "ocio_profile_version: 2\nroles:\n  default: only\n  scene_linear: only\n"
             "displays:\n  d:\n    - !<View> {name: v, colorspace: only}\n"
             "colorspaces:\n  - !<ColorSpace>\n    name: only\n";
    }
    ScopedOcioEnv env(path.c_str());
    auto conv = makeColorConverter("lin_rec709", "only");
    ASSERT_FALSE(conv.ok());
    EXPECT_EQ(conv.error().code, ErrorCode::InvalidArgument);
    EXPECT_NE(conv.error().message.find("only"), std::string::npos) << conv.error().message;
    EXPECT_NE(conv.error().message.find(path), std::string::npos) << conv.error().message;
    EXPECT_TRUE(makeColorConverter("only", "only").ok());
}

TEST(ColorOcioEnv, UnreadableConfigIsInputInvalid) {
    const std::string path = std::string(PROBE_BUILD_DIR) + "/no/such/config.ocio";
    ScopedOcioEnv env(path.c_str());
    auto conv = makeColorConverter("lin_rec709", "ACEScg");
    ASSERT_FALSE(conv.ok());
    EXPECT_EQ(conv.error().code, ErrorCode::InputInvalid);
    EXPECT_EQ(conv.error().path, path);
}

// --- the probe_ocio plugin (loaded on demand) ---------------------------------------------

// Linear Rec.709 -> ACES AP1 as published with the ACES reference configs (the matrix of
// Rec709ToAcesCgMatchesPublishedMatrix above).
constexpr double kRec709ToAp1[3][3] = {
    {0.613097, 0.339523, 0.047379}, {0.070194, 0.916354, 0.013452}, {0.020616, 0.109570, 0.869815}};

TEST(ColorPlugin, DefaultWorkingSpaceNeverMapsOpenColorIo) {
    if (detail::ocioPluginLoaded() || test::mapsLibrary("libOpenColorIO")) {
        // Another test of this process loaded the plugin (or dlopen()ed it): use a fresh process.
        EXPECT_EQ(test::runSelf("ColorPlugin.DefaultWorkingSpaceNeverMapsOpenColorIo"), 0);
        return;
    }
    ScopedOcioEnv env(nullptr);
    ASSERT_FALSE(test::mapsLibrary("libOpenColorIO")) << "the unit-test binary links OpenColorIO";
    const std::string dir = std::string(PROBE_BUILD_DIR) + "/test_scratch/color_plugin";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    // A 4x2 lat-long EXR (no chromaticities: lin_rec709) and a 2x1 .hdr of constant radiance.
    ExrImage exr;
    exr.width = 4;
    exr.height = 2;
    exr.channel_names = {"R", "G", "B"};
    exr.data.assign(3, std::vector<float>(8, 0.5f));
    ASSERT_TRUE(writeExr(dir + "/a.exr", exr));
    std::ofstream(dir + "/b.hdr", std::ios::binary) << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n"
                                                    << std::string("\x80\x80\x80\x81\x80\x80\x80\x81", 8);
    for (const char* file : {"/a.exr", "/b.hdr"}) {
        EnvInputOptions opt;
        opt.paths = {dir + file};
        opt.layout = Layout::LatLong;
        auto p = projectEnvironmentFile(opt);
        ASSERT_TRUE(p) << file << ": " << p.error().message;
        EXPECT_EQ(p->colorspace, "lin_rec709") << file;
    }
    // Identities of the built-in config need no plugin either.
    auto same = makeColorConverter("lin_rec709", "lin_rec709");
    ASSERT_TRUE(same.ok());
    EXPECT_TRUE((*same)->isIdentity());
    auto rec709 = makeChromaticitiesConverter(kRec709, "lin_rec709");
    ASSERT_TRUE(rec709.ok());
    EXPECT_TRUE((*rec709)->isIdentity());
    EXPECT_FALSE(detail::ocioPluginLoaded());
    EXPECT_FALSE(test::mapsLibrary("libOpenColorIO"));
    EXPECT_FALSE(test::mapsLibrary(detail::kOcioPluginName));

    // A real conversion loads the plugin (and OpenColorIO) and gives the published numbers.
    expectMatrix("lin_rec709", "ACEScg", kRec709ToAp1, kPublishedMatrixTol);
    EXPECT_TRUE(detail::ocioPluginLoaded());
    EXPECT_TRUE(test::mapsLibrary("libOpenColorIO"));
}

TEST(ColorPlugin, IdentitySpacesAreNoOpsOfTheBuiltinConfig) {
    // makeColorConverter(n, n) answers these without the plugin: each must be a canonical name of
    // the built-in config whose OpenColorIO processor is a no-op.
    ScopedOcioEnv env(nullptr);
    const detail::OcioApi* api = detail::ocioApi();
    ASSERT_NE(api, nullptr);
    const auto names = api->builtin_color_spaces();
    const std::array<float, 3> v{0.25f, 0.5f, 2.0f};
    for (const char* n : detail::kBuiltinIdentitySpaces) {
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
        auto conv = api->make_color_converter(n, n);
        ASSERT_TRUE(conv.ok()) << n << ": " << conv.error().message;
        EXPECT_TRUE((*conv)->isIdentity()) << n;
        std::array<float, 3> w = v;
        (*conv)->apply(w.data(), 1);
        EXPECT_EQ(w, v) << n;
    }
    // With $OCIO set, even an identity goes to the config (which may not know the name).
    const std::string path = std::string(PROBE_BUILD_DIR) + "/no/such/config.ocio";
    ScopedOcioEnv missing(path.c_str());
    auto conv = makeColorConverter("lin_rec709", "lin_rec709");
    ASSERT_FALSE(conv.ok());
    EXPECT_EQ(conv.error().code, ErrorCode::InputInvalid);
}

TEST(ColorPlugin, TheLoaderRefusesOtherPlugins) {
    // A .so file entry of $PROBE_PLUGIN_PATH is tried for every plugin: another plugin (here
    // probe_ocio.so itself, offered for a made-up plugin whose ABI symbol it lacks) is refused
    // with a reason, and a name found nowhere lists every place searched.
    const std::string ocio = std::string(PROBE_BUILD_DIR) + "/lib/" + detail::kOcioPluginName;
    ASSERT_TRUE(std::filesystem::exists(ocio)) << ocio;
    ::setenv("PROBE_PLUGIN_PATH", (ocio + ":/nonexistent-dir").c_str(), 1);
    const detail::PluginLoad load = detail::loadPlugin("probe_nothing.so", [](void* lib) {
        return detail::checkPluginAbi(lib, "probe_nothing_abi_version", 1, "probe_nothing");
    });
    const std::vector<std::string> candidates = detail::pluginCandidates("probe_nothing.so");
    ::unsetenv("PROBE_PLUGIN_PATH");
    EXPECT_EQ(load.lib, nullptr);
    EXPECT_EQ(load.failure.rfind("searched " + ocio + ", /nonexistent-dir/probe_nothing.so, ", 0), 0u) << load.failure;
    for (const auto& c : candidates) EXPECT_NE(load.failure.find(c), std::string::npos) << c;
    EXPECT_NE(load.failure.find(ocio + ": not a probe_nothing plugin"), std::string::npos) << load.failure;
    // An ABI version mismatch is named as such.
    ::setenv("PROBE_PLUGIN_PATH", ocio.c_str(), 1);
    const detail::PluginLoad old = detail::loadPlugin("probe_ocio.so", [](void* lib) {
        return detail::checkPluginAbi(lib, "probe_ocio_abi_version", PROBE_OCIO_ABI_VERSION + 1, "probe_ocio");
    });
    ::unsetenv("PROBE_PLUGIN_PATH");
    EXPECT_EQ(old.lib, nullptr);
    EXPECT_NE(old.failure.find(ocio + ": plugin ABI version " + std::to_string(PROBE_OCIO_ABI_VERSION) + ", expected " +
                               std::to_string(PROBE_OCIO_ABI_VERSION + 1)),
              std::string::npos)
        << old.failure;
}

}  // namespace
}  // namespace probe
