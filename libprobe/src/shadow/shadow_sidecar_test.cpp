// SPDX-License-Identifier: Apache-2.0
// ShadowSidecar and ShadowMapAttributes: the shadow-map formats written and read by one module
// (docs/shadowbake.md#json-sidecar).
#include <probe/shadow_sidecar.h>

#include <string>

#include <gtest/gtest.h>

namespace probe {
namespace {

glm::dmat4 testMatrix(double seed) {
    glm::dmat4 m(0.0);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = seed + 0.1 * (4 * c + r) + 1e-13 * r;
    return m;
}

ShadowSidecar testSidecar() {
    ShadowSidecar s;
    s.generator = "test 1.0";
    s.scene = "s.gltf";
    ShadowSidecarLight sun;
    sun.name = "sun";
    sun.type = LightKind::Directional;
    sun.node = 3;
    sun.light_index = 0;
    sun.color = glm::dvec3(1.0, 0.9, 0.8);
    sun.intensity = 4.5;
    sun.direction = glm::dvec3(0.0, -1.0, 0.0);
    sun.planar_plane = glm::dvec4(0, 1, 0, 0.5);
    sun.planar = testMatrix(7.0);
    ShadowSidecarMap cascade;
    cascade.file = "out_sun_n3_c0.exr";
    cascade.width = cascade.height = 64;
    cascade.cascade = 0;
    cascade.split_near = 0.1;
    cascade.split_far = 4.25;
    cascade.view = testMatrix(1.0);
    cascade.projection = testMatrix(2.0);
    cascade.view_projection = testMatrix(3.0);
    cascade.shadow_matrix = testMatrix(4.0);
    cascade.near_plane = 0.5;
    cascade.far_plane = 20.0;
    cascade.texel_world_size = 0.03125;
    cascade.bias_constant = 1e-6;
    cascade.bias_slope = 1.0;
    cascade.bias_normal = 0.5;
    cascade.moments = "esm";
    cascade.esm_exponent = 80.0;
    sun.maps.push_back(cascade);
    ShadowSidecarLight point;
    point.name = "bulb";
    point.type = LightKind::Point;
    point.range = 12.0;
    point.position = glm::dvec3(1, 2, 3);
    point.planar_plane = glm::dvec4(0, 1, 0, 0);  // no matrix: "planar": null
    ShadowSidecarMap face;
    face.file = "out_bulb_f2.exr";
    face.width = face.height = 32;
    face.row_zero_ndc_y = -1;
    face.face = 2;
    face.radial = true;
    face.view = testMatrix(5.0);
    face.projection = testMatrix(6.0);
    face.view_projection = face.projection * face.view;
    face.texel_world_size_per_metre = 0.0625;
    face.moments = "vsm";
    face.moments_blur = 1.5;
    point.maps.push_back(face);
    s.lights = {sun, point};
    return s;
}

TEST(ShadowSidecar, RoundTripsEveryMember) {
    const ShadowSidecar s = testSidecar();
    Result<ShadowSidecar> back = ShadowSidecar::parse(s.toText());
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->toText(), s.toText());  // what is read writes back the same bytes
    ASSERT_EQ(back->lights.size(), 2u);
    const ShadowSidecarLight& sun = back->lights[0];
    EXPECT_EQ(sun.node, 3);
    EXPECT_EQ(sun.color, glm::dvec3(1.0, 0.9, 0.8));
    EXPECT_FALSE(sun.position);
    ASSERT_TRUE(sun.planar);
    EXPECT_EQ(*sun.planar, testMatrix(7.0));
    const ShadowSidecarMap& c = sun.maps[0];
    EXPECT_EQ(c.cascade, 0);
    EXPECT_EQ(c.face, -1);
    EXPECT_EQ(c.split_far, 4.25);
    EXPECT_EQ(c.view, testMatrix(1.0));
    EXPECT_EQ(c.view_projection, testMatrix(3.0));
    ASSERT_TRUE(c.shadow_matrix);
    EXPECT_EQ(*c.shadow_matrix, testMatrix(4.0));
    EXPECT_EQ(c.moments, "esm");
    EXPECT_EQ(c.esm_exponent, 80.0);
    const ShadowSidecarLight& point = back->lights[1];
    EXPECT_FALSE(point.node);
    EXPECT_EQ(*point.position, glm::dvec3(1, 2, 3));
    EXPECT_TRUE(point.planar_plane && !point.planar);
    const ShadowSidecarMap& f = point.maps[0];
    EXPECT_TRUE(f.radial);
    EXPECT_FALSE(f.shadow_matrix);
    EXPECT_EQ(f.row_zero_ndc_y, -1);
    EXPECT_EQ(f.texel_world_size_per_metre, 0.0625);
    EXPECT_EQ(f.moments_blur, 1.5);
}

TEST(ShadowSidecar, WritesTheDocumentedMembers) {
    const auto j = testSidecar().toJson();
    const auto& face = j["lights"][1]["maps"][0];
    EXPECT_EQ(face["depth"], "radial");
    EXPECT_FALSE(face.contains("shadowMatrix"));
    EXPECT_FALSE(face.contains("texelWorldSize"));
    EXPECT_TRUE(j["lights"][1]["node"].is_null());
    EXPECT_TRUE(j["lights"][1]["planar"].is_null());
    EXPECT_FALSE(j["lights"][0].contains("innerConeAngle"));  // spots only
    EXPECT_EQ(j["lights"][0]["maps"][0]["texelWorldSize"], 0.03125);
}

TEST(ShadowSidecar, RefusesBadSidecarsNamingTheJsonPath) {
    const std::string map =
        R"({"file": "a.exr", "width": 4, "height": 4, "view": [1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1],
            "projection": [1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1], "shadowMatrix": [1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1],
            "near": 0.5, "far": 2, "bias": {"constant": 0, "slope": 1, "normal": 0.5}})";
    auto withMap = [&](const std::string& m) { return R"({"lights": [{"type": "spot", "maps": [)" + m + "]}]}"; };
    ASSERT_TRUE(ShadowSidecar::parse(withMap(map))) << ShadowSidecar::parse(withMap(map)).error().message;
    auto replace = [&](const std::string& from, const std::string& to) {
        std::string m = map;
        m.replace(m.find(from), from.size(), to);
        return withMap(m);
    };
    struct Bad {
        std::string text, needle;
    };
    for (const Bad& b : {
             Bad{"{\"lights\": [", "malformed JSON"},
             Bad{"{\"maps\": []}", "no \"lights\" array"},
             Bad{R"({"lights": [{"type": "laser", "maps": []}]})", "lights[0].type is not directional"},
             Bad{R"({"lights": [{"type": "spot"}]})", "lights[0].maps is not an array"},
             Bad{R"({"lights": [{"type": "spot", "color": [1, "1", 1], "maps": []}]})", "lights[0].color"},
             Bad{R"({"lights": [{"type": "spot", "planar": {"plane": [0,1,0]}, "maps": []}]})",
                 "lights[0].planar.plane"},
             Bad{replace("\"width\": 4", "\"width\": \"4\""), "lights[0].maps[0].width is not an integer"},
             Bad{replace("\"width\": 4", "\"width\": 40000"), "width/height out of range"},
             Bad{replace("\"near\": 0.5", "\"near\": null"), "lights[0].maps[0].near is missing"},
             Bad{replace("\"slope\": 1", "\"slope\": \"1\""), "lights[0].maps[0].bias.slope is not a number"},
             Bad{replace("\"shadowMatrix\"", "\"shadowMatrixX\""), "lights[0].maps[0].shadowMatrix is missing"},
             Bad{replace("\"file\": \"a.exr\"", "\"file\": 3"), "lights[0].maps[0].file is not a string"},
             Bad{replace("\"view\": [1,0,0,0,", "\"view\": ["), "lights[0].maps[0].view is not 16 numbers"},
         }) {
        Result<ShadowSidecar> r = ShadowSidecar::parse(b.text);
        ASSERT_FALSE(r) << b.text;
        EXPECT_EQ(r.error().code, ErrorCode::InputInvalid);
        EXPECT_EQ(r.error().hint, ErrorHint::ShadowSidecar);
        EXPECT_NE(r.error().message.find(b.needle), std::string::npos) << r.error().message;
    }
    // radial maps need no shadowMatrix
    EXPECT_TRUE(ShadowSidecar::parse(replace("\"shadowMatrix\"", "\"depth\": \"radial\", \"x\"")));
}

TEST(ShadowMapAttributes, RoundTripsThroughAnImage) {
    ShadowMapAttributes a;
    a.world_to_camera = glm::mat4(testMatrix(1.0));
    a.world_to_ndc = glm::mat4(testMatrix(2.0));
    a.radial = true;
    a.near_plane = 0.25f;
    a.far_plane = 9.5f;
    a.row_zero_ndc_y = -1.0f;
    a.esm_exponent = 80.0f;
    ExrImage img;
    a.applyTo(img);
    EXPECT_EQ(img.string_attributes.at("probe:depth"), "radial");
    EXPECT_EQ(img.float_attributes.at("probe:far"), 9.5f);
    Result<ShadowMapAttributes> back = ShadowMapAttributes::from(img);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->world_to_camera, a.world_to_camera);
    EXPECT_EQ(back->world_to_ndc, a.world_to_ndc);
    EXPECT_TRUE(back->radial);
    EXPECT_EQ(back->near_plane, 0.25f);
    EXPECT_EQ(back->row_zero_ndc_y, -1.0f);
    EXPECT_EQ(back->esm_exponent, 80.0f);
    img.float_attributes.erase("probe:near");
    Result<ShadowMapAttributes> missing = ShadowMapAttributes::from(img);
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("probe:near"), std::string::npos);
    img.string_attributes["probe:depth"] = "linear";
    EXPECT_FALSE(ShadowMapAttributes::from(img));
}

}  // namespace
}  // namespace probe
