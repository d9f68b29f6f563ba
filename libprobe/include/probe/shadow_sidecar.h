// SPDX-License-Identifier: Apache-2.0
// The shadow-map formats (docs/shadowbake.md#json-sidecar, docs/shadowbake.md#exr-maps): the JSON
// sidecar that lists the lights and their maps, and the header attributes of each map's EXR.
// This module is their one owner: shadowbake writes them through it (bakeShadows() returns a
// ShadowSidecar, renderShadowMap() sets ShadowMapAttributes), probeview reads them through it.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <probe/error.h>
#include <probe/scene.h>
#include <probe/exr_image.h>

namespace probe {

/// One map of a light in the sidecar. Matrices are glm (column-major, as the JSON's 16 numbers).
struct ShadowSidecarMap {
    std::string file;  ///< the map's file name, relative to the sidecar's folder
    int width = 0, height = 0;
    int row_zero_ndc_y = 1;  ///< NDC y of EXR row 0: +1, or -1 for cube faces
    int face = -1;           ///< 0..5 for cube faces, else -1 (absent)
    int cascade = -1;        ///< cascade index, else -1 (absent); then split_near/split_far
    double split_near = 0.0, split_far = 0.0;
    glm::dmat4 view{1.0}, projection{1.0}, view_projection{1.0};
    std::optional<glm::dmat4> shadow_matrix;  ///< absent for radial (cube-face) maps
    double near_plane = 0.0, far_plane = 0.0;
    bool radial = false;                      ///< "depth": "radial" (|p - light|) or "view-z"
    double texel_world_size = 0.0;            ///< directional and cascade maps (else 0, absent)
    double texel_world_size_per_metre = 0.0;  ///< spot and point maps (written when texel_world_size is 0)
    double bias_constant = 0.0, bias_slope = 0.0, bias_normal = 0.0;
    std::string moments;  ///< "", "vsm" (with moments_blur) or "esm" (with esm_exponent)
    double moments_blur = 0.0, esm_exponent = 0.0;
    std::vector<float> z;  ///< not in the JSON: width * height depths (row 0 = EXR row 0), filled by the caller
};

/// One light of the sidecar.
struct ShadowSidecarLight {
    std::string name;
    LightKind type = LightKind::Directional;  ///< written as "directional", "point" or "spot"
    std::optional<int> node;                  ///< null for command-line lights
    int light_index = -1;                     ///< KHR_lights_punctual index, -1: absent
    glm::dvec3 color{1.0};
    double intensity = 1.0;
    double range = 0.0;                                        ///< 0: absent (infinite)
    glm::dvec3 direction{0.0, 0.0, -1.0};                      ///< where the light travels
    std::optional<glm::dvec3> position;                        ///< point and spot lights
    double inner_cone = 0.0, outer_cone = 0.7853981633974483;  ///< written for spots
    /// "planar": the plane (A, B, C, D) and its projection-shadow matrix; `planar` empty writes
    /// "planar": null (the light lies on the plane).
    std::optional<glm::dvec4> planar_plane;
    std::optional<glm::dmat4> planar;
    std::vector<ShadowSidecarMap> maps;
};

/// The sidecar document.
struct ShadowSidecar {
    std::string generator;  ///< "TOOL VERSION" (set by the tool that writes it)
    std::string scene;      ///< the scene's file name
    std::vector<ShadowSidecarLight> lights;

    nlohmann::ordered_json toJson() const;
    /// The text shadowbake writes: toJson() with 2-space indentation and a final newline.
    std::string toText() const;

    /// Reads a sidecar: "lights" is required, each light's "type" and "maps"; each map's "file",
    /// "width", "height" (1..16384), "view", "projection", "near", "far", "bias" and, unless
    /// radial, "shadowMatrix". Every member read is type-checked; unknown members are ignored.
    /// Errors: InputInvalid naming the JSON path (hint ErrorHint::ShadowSidecar; no path set).
    static Result<ShadowSidecar> parse(std::string_view text);
};

/// The header attributes of a shadow map's EXR (docs/shadowbake.md#exr-maps).
struct ShadowMapAttributes {
    glm::mat4 world_to_camera{1.0f};  ///< "worldToCamera": the view with z flipped (OpenEXR's camera looks down +Z)
    glm::mat4 world_to_ndc{1.0f};     ///< "worldToNDC": the shadow matrix with its z row zeroed
    bool radial = false;              ///< "probe:depth": "radial" or "view-z"
    float near_plane = 0.0f, far_plane = 0.0f;  ///< "probe:near", "probe:far"
    float row_zero_ndc_y = 1.0f;                ///< "probe:rowZeroNdcY"
    std::optional<float> esm_exponent;          ///< "esmExponent" (ESM maps)

    /// Sets the attributes on an image to write.
    void applyTo(ExrImage& image) const;
    /// Reads them back from an image's attributes.
    /// Errors: InputInvalid naming the missing or wrongly valued attribute.
    static Result<ShadowMapAttributes> from(const ExrImage& image);
};

}  // namespace probe
