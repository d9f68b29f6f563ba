// SPDX-License-Identifier: Apache-2.0
// ShDocument: the SH JSON document written and read by one module (docs/shproject.md#json-output).
#include <probe/sh_document.h>

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include <probe/irradiance.h>

namespace probe {
namespace {

const std::string kNine = "[[1,2,3],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0.5,0,0]]";

ShCoeffs testRadiance() {
    ShCoeffs L = ShCoeffs::zero(2);
    for (int i = 0; i < 9; ++i) L.rgb[size_t(i)] = glm::dvec3(1.0 / (i + 1), -0.1 * i, 0.3 + 1e-17 * i);
    return L;
}

TEST(ShDocument, RoundTripsEveryMember) {
    ShDocumentConvention conv;
    conv.window = Window::Hann;
    conv.cutoff = 3.5;
    conv.transform = glm::dmat3(0, 0, -1, 0, 1, 0, 1, 0, 0);
    conv.working_space = "ACEScg";
    ShDocument doc = ShDocument::fromRadiance("test 1.0", testRadiance(), conv);
    doc.input = ShDocumentInput{"a b.exr", Layout::LatLong, LatLongConvention::OpenExr, LatLongSource::Option, 64,
                                32,        "lin_rec709"};
    doc.stats = ShDocumentStats{12.5, glm::dvec3(-1, 0, 0), glm::dvec3(7, 8, 9), glm::dvec3(0.25), 3, 4};

    Result<ShDocument> back = ShDocument::parse(doc.toJson().dump());
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->generator, "test 1.0");
    EXPECT_EQ(back->convention.order, 2);
    EXPECT_EQ(back->convention.window, Window::Hann);
    EXPECT_EQ(back->convention.cutoff, 3.5);
    EXPECT_EQ(back->convention.transform, conv.transform);
    EXPECT_EQ(back->convention.working_space, "ACEScg");
    ASSERT_TRUE(back->radiance && back->irradiance && back->matrices && back->input && back->stats);
    // Doubles round-trip exactly through the text.
    EXPECT_EQ(back->radiance->rgb, testRadiance().rgb);
    EXPECT_EQ(back->irradiance->rgb, irradianceFromRadiance(testRadiance()).rgb);
    const IrradianceMatrices m = irradianceMatrices(testRadiance());
    for (int c = 0; c < 3; ++c) EXPECT_EQ(back->matrices->m[size_t(c)], m.m[size_t(c)]) << c;
    EXPECT_EQ(back->input->path, "a b.exr");
    EXPECT_EQ(back->input->convention, LatLongConvention::OpenExr);
    EXPECT_EQ(back->input->width, 64);
    EXPECT_EQ(back->input->height, 32);
    EXPECT_EQ(back->stats->max, glm::dvec3(7, 8, 9));
    EXPECT_EQ(back->stats->negative_pixels, 4);
    // And the text itself is stable: writing what was read gives the same JSON.
    EXPECT_EQ(back->toJson().dump(), doc.toJson().dump());
}

TEST(ShDocument, WindowNoneWritesNullCutoffAndNoInputMeansNoMember) {
    ShDocument doc = ShDocument::fromRadiance("g", testRadiance(), {});
    const auto j = doc.toJson();
    EXPECT_TRUE(j["convention"]["cutoff"].is_null());
    EXPECT_FALSE(j.contains("input"));
    EXPECT_FALSE(j.contains("stats"));
}

TEST(ShDocument, PartialDocumentsParse) {
    Result<ShDocument> ok =
        ShDocument::parse("{\"radiance\": " + kNine + ", \"convention\": {\"order\": 2, \"window\": \"hann\"}}");
    ASSERT_TRUE(ok) << ok.error().message;
    EXPECT_EQ(ok->radiance->order, 2);
    EXPECT_EQ(ok->radiance->rgb[0], glm::dvec3(1, 2, 3));
    EXPECT_EQ(ok->radiance->rgb[8].x, 0.5);
    EXPECT_EQ(ok->convention.window, Window::Hann);
    EXPECT_FALSE(ok->matrices);
    EXPECT_EQ(ShDocument::parse("{\"radiance\": [[1,1,1]]}")->radiance->order, 0);
    Result<ShDocument> m = ShDocument::parse(R"({"matrices": {"r": [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,2]],
        "g": [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,3]], "b": [[1,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,4]]}})");
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_FALSE(m->radiance);
    EXPECT_EQ(m->matrices->m[1][3][3], 3.0);
    EXPECT_EQ(m->matrices->m[2][0][0], 1.0);
    EXPECT_TRUE(ShDocument::parse("{\"futureMember\": {\"x\": [1]}}"));
}

TEST(ShDocument, RefusesBadDocumentsNamingTheJsonPath) {
    struct Bad {
        std::string text, needle;
        ErrorCode code;
    };
    for (const Bad& b :
         {Bad{"{\"radiance\": [[1,2,3],", "malformed", ErrorCode::InputInvalid},
          Bad{"{\"radiance\": [[1,1,1],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}", "has 8 coefficients",
              ErrorCode::InputInvalid},
          Bad{"{\"radiance\": [[NaN,1,1]" + kNine.substr(8) + "}", "NaN", ErrorCode::InputInvalid},
          Bad{"{\"radiance\": [[null,1,1]" + kNine.substr(8) + "}", "radiance[0][0] is not a number (null",
              ErrorCode::InputInvalid},
          Bad{"{\"radiance\": [[1,1]" + kNine.substr(8) + "}", "radiance[0] is not an [r, g, b]",
              ErrorCode::InputInvalid},
          Bad{"{\"radiance\": " + kNine + ", \"convention\": {\"order\": 3}}", "convention.order",
              ErrorCode::InputInvalid},
          Bad{"[1, 2]", "not a JSON object", ErrorCode::InputInvalid},
          // wrongly typed members, anywhere
          Bad{"{\"convention\": {\"window\": 2}}", "convention.window is not a string", ErrorCode::InputInvalid},
          Bad{"{\"convention\": {\"window\": \"auto\"}}", "convention.window 'auto'", ErrorCode::InputInvalid},
          Bad{"{\"convention\": {\"cutoff\": \"3\"}}", "convention.cutoff is not a number", ErrorCode::InputInvalid},
          Bad{"{\"convention\": {\"transform\": [[1,0,0],[0,1,0],[0,0]]}}", "convention.transform[2]",
              ErrorCode::InputInvalid},
          Bad{"{\"convention\": []}", "\"convention\" is not an object", ErrorCode::InputInvalid},
          Bad{"{\"generator\": 1}", "generator is not a string", ErrorCode::InputInvalid},
          Bad{"{\"input\": {\"width\": \"64\"}}", "input.width", ErrorCode::InputInvalid},
          Bad{"{\"input\": {\"layout\": \"sphere\"}}", "input.layout 'sphere'", ErrorCode::InputInvalid},
          Bad{"{\"stats\": {\"max\": [1, 2]}}", "stats.max", ErrorCode::InputInvalid},
          Bad{"{\"matrices\": {\"r\": [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0]]}}", "matrices.r[3] is not 4 numbers",
              ErrorCode::InputInvalid},
          Bad{"{\"matrices\": {\"r\": [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,1]]}}", "matrices.g",
              ErrorCode::InputInvalid},
          Bad{"{\"irradiance\": [[1,1,1]], \"radiance\": " + kNine + "}", "different coefficient counts",
              ErrorCode::InputInvalid}}) {
        Result<ShDocument> r = ShDocument::parse(b.text);
        ASSERT_FALSE(r) << b.text;
        EXPECT_EQ(r.error().code, b.code) << b.text;
        EXPECT_EQ(r.error().hint, ErrorHint::ShDocument) << b.text;
        EXPECT_TRUE(r.error().path.empty());
        EXPECT_NE(r.error().message.find(b.needle), std::string::npos) << r.error().message;
    }
    // 1e999 overflows: nlohmann refuses it as malformed or yields Inf (NonFinite); both are exit 2.
    Result<ShDocument> big = ShDocument::parse("{\"radiance\": [[1e999,1,1]" + kNine.substr(8) + "}");
    ASSERT_FALSE(big);
    EXPECT_TRUE(big.error().code == ErrorCode::InputInvalid || big.error().code == ErrorCode::NonFinite);
}

// docs/sun.md#json: the sun and the extraction options survive the round trip; a null sun keeps its reason.
TEST(ShDocument, RoundTripsTheSun) {
    ShDocument doc = ShDocument::fromRadiance("shproject test", ShCoeffs::zero(2), {});
    Sun s;
    s.to_sun = glm::normalize(glm::dvec3(0.3, 0.8, -0.2));
    s.illuminance = glm::dvec3(9.5, 9.0, 8.0);
    s.angular_radius = 0.02;
    s.solid_angle = 2.0 * 3.14159265358979323846 * (1.0 - std::cos(0.02));
    s.extent = 0.05;
    s.share = 0.6;
    s.texel_count = 42;
    SunOptions o;
    o.threshold = 50.0;
    doc.sun = ShDocumentSun{o, s, ""};
    const nlohmann::ordered_json j = doc.toJson();
    EXPECT_EQ(j["convention"]["radianceOf"], "residual");
    EXPECT_EQ(j["sun"]["intensity"], 9.5);
    Result<ShDocument> back = ShDocument::parse(j.dump());
    ASSERT_TRUE(back) << back.error().message;
    ASSERT_TRUE(back->sun && back->sun->sun);
    const Sun& b = *back->sun->sun;
    EXPECT_EQ(b.illuminance, s.illuminance);
    EXPECT_NEAR(glm::length(b.to_sun - s.to_sun), 0.0, 1e-15);
    EXPECT_NEAR(b.angular_radius, s.angular_radius, 1e-15);
    EXPECT_NEAR(b.solid_angle, s.solid_angle, 1e-15);
    EXPECT_NEAR(b.extent, s.extent, 1e-15);
    EXPECT_EQ(b.texel_count, 42);
    EXPECT_EQ(back->sun->options.threshold, 50.0);

    doc.sun = ShDocumentSun{o, std::nullopt, "no texel reaches 50x the mean luminance"};
    const nlohmann::ordered_json n = doc.toJson();
    EXPECT_TRUE(n["sun"].is_null());
    EXPECT_EQ(n["convention"]["radianceOf"], "map");
    back = ShDocument::parse(n.dump());
    ASSERT_TRUE(back && back->sun);
    EXPECT_FALSE(back->sun->sun);
    EXPECT_EQ(back->sun->reason, "no texel reaches 50x the mean luminance");

    for (const char* bad :
         {R"({"sun": 1})", R"({"sun": {"to_sun": [1, 1, 0], "illuminance": [1, 1, 1], "angular_radius_deg": 1}})",
          R"({"sun": {"to_sun": [0, 1, 0], "illuminance": [-1, 1, 1], "angular_radius_deg": 1}})",
          R"({"sun": {"to_sun": [0, 1, 0], "illuminance": [1, 1, 1], "angular_radius_deg": 50}})",
          R"({"sun": {"to_sun": [0, 1, 0], "illuminance": [1, 1, 1]}})"}) {
        Result<ShDocument> r = ShDocument::parse(bad);
        ASSERT_FALSE(r) << bad;
        EXPECT_EQ(r.error().code, ErrorCode::InputInvalid) << bad;
        EXPECT_NE(r.error().message.find("sun"), std::string::npos) << r.error().message;
    }
}

TEST(ShDocument, ProfileDocumentWrapsStructuredData) {
    ShDocument doc = ShDocument::fromRadiance("g", testRadiance(), {});
    Result<nlohmann::ordered_json> p = doc.toProfileJson(ShProfile::Gltf, UnityFrame::GltfImport);
    ASSERT_TRUE(p) << p.error().message;
    EXPECT_EQ((*p)["profile"], "gltf");
    EXPECT_EQ((*p)["convention"], doc.conventionJson());
    // the data is the structured form of what renderShProfile prints
    EXPECT_EQ((*p)["data"].dump(), *renderShProfile(ShProfile::Gltf, testRadiance(), UnityFrame::GltfImport));
    EXPECT_FALSE(doc.toProfileJson(ShProfile::Glsl, UnityFrame::GltfImport));
    ShDocument none;
    EXPECT_FALSE(none.toProfileJson(ShProfile::Gltf, UnityFrame::GltfImport));
}

}  // namespace
}  // namespace probe
