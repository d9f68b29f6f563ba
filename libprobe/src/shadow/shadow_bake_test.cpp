// SPDX-License-Identifier: Apache-2.0
// Light views, shadow matrices, cascades, planar matrices and the JSON sidecar.
#include <probe/gltf_scene.h>
#include <probe/shadow_bake.h>

#include <cmath>
#include <random>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scene/gltf_test_util.h"

namespace probe {
namespace {

// Double-precision identities (matrix products of unit-scale values).
constexpr double kMatTol = 1e-9;

std::string scratch(const std::string& name) {
    return std::string(PROBE_BUILD_DIR) + "/test_scratch/shadow_bake/" + name;
}

Scene groundAndBox(const std::string& name, bool camera = false) {
    test::GltfBuilder b;
    std::vector<glm::vec3> p;
    std::vector<std::uint32_t> idx;
    test::appendQuad(p, idx, {0, 0, 0}, {20, 0, 0}, {0, 0, -20});
    test::appendBox(p, idx, {-0.5f, 0.0f, -0.5f}, {0.5f, 1.0f, 0.5f});
    b.addNode({{"mesh", b.addTriangles(p, idx)}});
    int l = b.addLight({{"type", "directional"}, {"name", "Sun light!"}, {"intensity", 3.0}});
    // rotation −60° about X: the light's −Z points down and toward −Z
    double a = -3.14159265358979323846 / 3 / 2;
    b.addNode(
        {{"rotation", {std::sin(a), 0, 0, std::cos(a)}}, {"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}});
    if (camera) {
        b.doc["cameras"] = {{{"type", "perspective"},
                             {"name", "Main"},
                             {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 30.0}}}}};
        b.addNode({{"camera", 0}, {"translation", {0, 2, 8}}});
    }
    auto s = loadGltfScene(b.write(scratch(name), "s"));
    EXPECT_TRUE(s.ok());
    return std::move(*s);
}

TEST(ShadowBake, NodeLightAxesAndFileNames) {
    Scene s = groundAndBox("axes");
    auto lights = selectLights(s, BakeOptions{});
    ASSERT_TRUE(lights.ok());
    ASSERT_EQ(lights->size(), 1u);
    glm::dmat4 v = lightViewMatrix((*lights)[0]);
    // the view maps the node's −Z to −Z and +X to +X
    glm::dvec3 fwd = -glm::dvec3((*lights)[0].world[2]);
    glm::dvec4 vf = v * glm::dvec4(fwd, 0.0);
    EXPECT_NEAR(vf.z, -1.0, kMatTol);
    EXPECT_NEAR((v * glm::dvec4(1, 0, 0, 0)).x, 1.0, kMatTol);
    BakeOptions o;
    o.prefix = "dir/out";
    o.size = 16;
    auto plans = planShadowMaps(s, *lights, o);
    ASSERT_TRUE(plans.ok());
    EXPECT_EQ((*plans)[0].file, "dir/out_Sunlight_n1.exr");
    // selection by name and by index; a wrong name lists the lights and the options
    o.light = "0";
    EXPECT_TRUE(selectLights(s, o).ok());
    o.light = "Moon";
    auto bad = selectLights(s, o);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("Sun light!"), std::string::npos);
    EXPECT_EQ(bad.error().message.find("--"), std::string::npos);  // no option named: the hint is the tool's
    EXPECT_EQ(bad.error().hint, ErrorHint::LightNotFound);
}

TEST(ShadowBake, ShadowMatrixGivesTexelAndDepth) {
    Scene s = groundAndBox("smatrix");
    std::vector<SceneLight> lights = {commandLineLight(LightKind::Directional, {}, {0.2, -1, 0.3}),
                                      commandLineLight(LightKind::Spot, {1, 5, 2}, {-0.1, -1, -0.3}, 0.6)};
    BakeOptions o;
    o.size = 64;
    auto plans = planShadowMaps(s, lights, o);
    ASSERT_TRUE(plans.ok());
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-1, 1);
    for (const MapPlan& m : *plans) {
        glm::dmat4 S = shadowMatrix(m), PV = m.raster.projection * m.raster.view;
        bool perspective = m.raster.projection[3][3] == 0.0;
        for (int k = 0; k < 50; ++k) {
            glm::dvec3 p(3 * U(rng), 1 + U(rng), 3 * U(rng));
            glm::dvec4 q = S * glm::dvec4(p, 1), c = PV * glm::dvec4(p, 1);
            double zview = (m.raster.view * glm::dvec4(p, 1)).z;
            EXPECT_NEAR(q.x / q.w, 0.5 * (c.x / c.w + 1), kMatTol);
            EXPECT_NEAR(q.y / q.w, 0.5 * (1 - c.y / c.w), kMatTol);  // v = 0 is EXR row 0 (NDC y = +1)
            EXPECT_NEAR(q.z, -zview, kMatTol * 10);
            if (perspective)
                EXPECT_NEAR(q.w, q.z, kMatTol * 10);
            else
                EXPECT_NEAR(q.w, 1.0, kMatTol);
        }
    }
}

TEST(ShadowBake, WideSpotBecomesCubeAndPointHasSixFaces) {
    Scene s = groundAndBox("wide");
    BakeOptions o;
    o.size = 8;
    auto plans = planShadowMaps(s, {commandLineLight(LightKind::Spot, {0, 3, 0}, {0, -1, 0}, 1.2)}, o);
    ASSERT_TRUE(plans.ok());
    ASSERT_EQ(plans->size(), 6u);
    for (int f = 0; f < 6; ++f) {
        EXPECT_EQ((*plans)[std::size_t(f)].face, f);
        EXPECT_TRUE((*plans)[std::size_t(f)].radial);
        EXPECT_NEAR((*plans)[std::size_t(f)].texel_world_size_per_metre, 2.0 / 8, kMatTol);
    }
    // face +Y looks up with up = +Z (GL cube convention)
    glm::dmat4 expect = glm::lookAt(glm::dvec3(0, 3, 0), glm::dvec3(0, 4, 0), glm::dvec3(0, 0, 1));
    for (int k = 0; k < 16; ++k)
        EXPECT_NEAR(glm::value_ptr((*plans)[2].raster.view)[k], glm::value_ptr(expect)[k], kMatTol);
}

TEST(ShadowBake, CascadesCoverSlicesAndAreStableUnderRotation) {
    Scene s = groundAndBox("cascades", true);
    BakeOptions o;
    o.size = 256;
    o.camera = "Main";
    o.cascades = 3;
    auto lights = selectLights(s, o);
    ASSERT_TRUE(lights.ok());
    auto plans = planShadowMaps(s, *lights, o);
    ASSERT_TRUE(plans.ok());
    ASSERT_EQ(plans->size(), 3u);
    const double n = 0.1, f = 30.0, lambda = 0.5;
    for (int i = 0; i < 3; ++i) {
        const MapPlan& m = (*plans)[std::size_t(i)];
        EXPECT_EQ(m.cascade, i);
        double a = lambda * n * std::pow(f / n, i / 3.0) + (1 - lambda) * (n + (f - n) * i / 3.0);
        double b = lambda * n * std::pow(f / n, (i + 1) / 3.0) + (1 - lambda) * (n + (f - n) * (i + 1) / 3.0);
        EXPECT_NEAR(m.split_near, a, 1e-12);
        EXPECT_NEAR(m.split_far, b, 1e-12);
        // every corner of the slice projects inside the map (camera at (0,2,8) looking down −Z)
        double ty = std::tan(0.4), tx = ty * o.aspect;
        for (int k = 0; k < 8; ++k) {
            double d = (k & 4) ? b : a;
            glm::dvec3 corner(((k & 1) ? 1 : -1) * tx * d, 2 + ((k & 2) ? 1 : -1) * ty * d, 8 - d);
            glm::dvec4 c = m.raster.projection * m.raster.view * glm::dvec4(corner, 1.0);
            EXPECT_LE(std::abs(c.x / c.w), 1.0) << i << " " << k;
            EXPECT_LE(std::abs(c.y / c.w), 1.0) << i << " " << k;
        }
        // texel snapping: the map centre sits on the texel grid of the light space
        double texel = m.texel_world_size;
        glm::dvec4 centre = glm::inverse(m.raster.view) * glm::dvec4(0, 0, 0, 1);
        glm::dmat4 rot = m.raster.view;
        rot[3] = glm::dvec4(0, 0, 0, 1);
        glm::dvec4 lc = rot * centre;
        EXPECT_NEAR(lc.x / texel, std::round(lc.x / texel), 1e-6);
        EXPECT_NEAR(lc.y / texel, std::round(lc.y / texel), 1e-6);
    }
    // rotating the camera about its own position leaves every cascade's size unchanged
    Scene r = s;
    r.cameras[0].world = r.cameras[0].world * glm::rotate(glm::dmat4(1.0), 0.7, glm::dvec3(0, 1, 0)) *
                         glm::rotate(glm::dmat4(1.0), 0.2, glm::dvec3(1, 0, 0));
    auto plans2 = planShadowMaps(r, *lights, o);
    ASSERT_TRUE(plans2.ok());
    for (int i = 0; i < 3; ++i) {
        EXPECT_DOUBLE_EQ((*plans2)[std::size_t(i)].texel_world_size, (*plans)[std::size_t(i)].texel_world_size);
        EXPECT_DOUBLE_EQ((*plans2)[std::size_t(i)].raster.projection[0][0],
                         (*plans)[std::size_t(i)].raster.projection[0][0]);
    }
}

TEST(ShadowBake, PlanarMatrixProjectsOntoThePlaneAlongTheLight) {
    const glm::dvec4 plane(0, 1, 0, -0.25);  // y = 0.25
    for (const SceneLight& l : {commandLineLight(LightKind::Directional, {}, {0.3, -1, 0.1}),
                                commandLineLight(LightKind::Point, {1, 4, -2}, {0, 0, -1})}) {
        auto M = planarShadowMatrix(-plane, l);  // the sign is fixed internally
        ASSERT_TRUE(M.has_value());
        for (glm::dvec3 p : {glm::dvec3(0.3, 1.5, 0.2), glm::dvec3(-1, 2, 3)}) {
            glm::dvec4 q = *M * glm::dvec4(p, 1.0);
            ASSERT_GT(q.w, 0.0);
            glm::dvec3 s = glm::dvec3(q) / q.w;
            EXPECT_NEAR(s.y, 0.25, kMatTol);
            glm::dvec3 toward = l.type == LightKind::Directional ? glm::dvec3(l.world[2]) : glm::dvec3(l.world[3]) - s;
            glm::dvec3 c = glm::cross(glm::normalize(p - s), glm::normalize(toward));
            EXPECT_NEAR(glm::length(c), 0.0, 1e-9);  // p lies between the shadow point and the light
        }
    }
}

TEST(ShadowBake, JsonSidecarHasSpecFields) {
    Scene s = groundAndBox("json");
    BakeOptions o;
    o.size = 32;
    o.prefix = "x/pre";
    o.scene_name = "s.gltf";
    o.moments = MomentsMode::Vsm;
    o.planar = glm::dvec4(0, 1, 0, 0);
    std::vector<std::string> names;
    auto text = bakeShadows(s, o, ExecOptions{}, [&](const MapPlan& m, const ExrImage& img) -> Status {
        names.push_back(m.file);
        EXPECT_EQ(img.channel_names, (std::vector<std::string>{"Z", "M1", "M2"}));
        EXPECT_TRUE(img.m44f_attributes.count("worldToCamera") && img.m44f_attributes.count("worldToNDC"));
        Result<ShadowMapAttributes> a = ShadowMapAttributes::from(img);  // what the sidecar module reads back
        EXPECT_TRUE(a && !a->radial && a->near_plane == float(m.near_plane) && a->far_plane == float(m.far_plane));
        return {};
    });
    ASSERT_TRUE(text.ok());
    auto j = nlohmann::json::parse(text->toText());
    EXPECT_EQ(j["scene"], "s.gltf");
    const auto& L = j["lights"][0];
    EXPECT_EQ(L["name"], "Sun light!");
    EXPECT_EQ(L["type"], "directional");
    EXPECT_EQ(L["node"], 1);
    EXPECT_EQ(L["intensity"], 3.0);
    ASSERT_TRUE(L["planar"].is_object());
    const auto& m = L["maps"][0];
    EXPECT_EQ(m["file"], "pre_Sunlight_n1.exr");
    for (const char* k : {"view", "projection", "viewProjection", "shadowMatrix"}) EXPECT_EQ(m[k].size(), 16u) << k;
    for (const char* k : {"width", "height", "rowZeroNdcY", "near", "far", "depth", "texelWorldSize", "bias"})
        EXPECT_TRUE(m.contains(k)) << k;
    EXPECT_EQ(m["depth"], "view-z");
    EXPECT_EQ(m["rowZeroNdcY"], 1);
    EXPECT_LT(m["near"].get<double>(), m["far"].get<double>());
    EXPECT_EQ(names, std::vector<std::string>{"x/pre_Sunlight_n1.exr"});
}

}  // namespace
}  // namespace probe
