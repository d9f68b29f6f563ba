// SPDX-License-Identifier: Apache-2.0
// The lights and shadow maps probeview shades with: from shadowbake's JSON sidecar (docs/shadowbake.md) or,
// without one, from the scene's KHR_lights_punctual lights (unshadowed).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <probe/error.h>
#include <probe/gltf_scene.h>
#include <probe/shadow_bake.h>

namespace probe::view {

/// One map of the sidecar (matrices converted from the JSON's column-major arrays).
struct ShadowMapInfo {
    std::string file;       ///< absolute or relative-to-cwd path (the JSON's name joined to its folder)
    std::string file_name;  ///< the JSON's "file" as written
    int width = 0, height = 0;
    int row_zero_ndc_y = 1;
    glm::dmat4 view{1.0}, projection{1.0}, shadow_matrix{1.0};
    double near_plane = 0.0, far_plane = 0.0;
    bool radial = false;
    double texel_world_size = 0.0, texel_world_size_per_metre = 0.0;
    double bias_constant = 0.0, bias_slope = 0.0, bias_normal = 0.0;
    int face = -1, cascade = -1;
    double split_near = 0.0, split_far = 0.0;
    std::vector<float> z;  ///< width*height, row 0 = EXR row 0 (filled by loadShadowMaps)
};

/// A light as probeview shades it (docs/probeview.md).
struct ShadeLight {
    std::string name;
    LightKind type = LightKind::Directional;
    glm::dvec3 color{1.0};
    double intensity = 1.0;
    glm::dvec3 position{0.0};
    glm::dvec3 direction{0.0, 0.0, -1.0};  ///< the direction the light travels (node -Z)
    double range = 0.0;                    ///< 0 = infinite
    double inner_cone = 0.0, outer_cone = 0.7853981633974483;
    std::vector<ShadowMapInfo> maps;  ///< empty: unshadowed
};

/// Reads shadowbake's sidecar (ShadowSidecar::parse, shadow_sidecar.h); map files are resolved
/// against the sidecar's folder. Errors: those of ShadowSidecar::parse, with `path` set.
Result<std::vector<ShadeLight>> parseShadowJson(const std::string& text, const std::string& path);

/// Reads every map's Z channel (float EXR, channel "Z").
/// Errors: InputUnreadable/InputInvalid (missing file, no Z channel, size differs from the JSON).
Status loadShadowMaps(std::vector<ShadeLight>& lights);

/// The sidecar fields of a map planned in-process (what parseShadowJson would read from the
/// JSON shadowbake writes for it); `file`, `file_name` and `z` are left empty.
ShadowMapInfo shadowMapInfoFromPlan(const MapPlan& plan);

/// The scene's lights, unshadowed.
std::vector<ShadeLight> sceneLights(const Scene& scene);

/// Reads the float channel `channel` of an EXR through libprobe's reader (row 0 = the data
/// window's top row). Errors: those of readImage().
Result<std::vector<float>> readExrChannel(const std::string& path, const std::string& channel, int& width, int& height);

}  // namespace probe::view
