// SPDX-License-Identifier: Apache-2.0
// shadowbake's JSON sidecar (docs/shadowbake.md#outputs) read back into plain data: the lights,
// their maps and every matrix and scalar the sidecar carries. What probeview shades with and
// probediff compares. The maps' depth images are not read here (no file I/O): callers fill
// SidecarMap::z from the EXR named by SidecarMap::file.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <probe/error.h>

namespace probe {

/// One map of the sidecar. Matrices are converted from the JSON's column-major arrays.
struct SidecarMap {
    std::string file;  ///< the JSON's "file": a name relative to the sidecar's folder
    int width = 0, height = 0;
    int row_zero_ndc_y = 1;
    int face = -1, cascade = -1;  ///< -1 when absent
    double split_near = 0.0, split_far = 0.0;
    glm::dmat4 view{1.0}, projection{1.0}, view_projection{1.0};
    std::optional<glm::dmat4> shadow_matrix;  ///< absent for radial (cube-face) maps
    double near_plane = 0.0, far_plane = 0.0;
    bool radial = false;  ///< "depth": "radial" (|p - light|) or "view-z" (-z_view)
    double texel_world_size = 0.0, texel_world_size_per_metre = 0.0;
    double bias_constant = 0.0, bias_slope = 0.0, bias_normal = 0.0;
    std::string moments;   ///< "" (none), "vsm" or "esm"
    std::vector<float> z;  ///< width * height depths, row 0 = EXR row 0 (filled by the caller)
};

/// One light of the sidecar.
struct SidecarLight {
    std::string name;
    std::string type;         ///< "directional", "point" or "spot"
    std::optional<int> node;  ///< null for command-line lights
    glm::dvec3 color{1.0};
    double intensity = 1.0;
    double range = 0.0;  ///< 0 = infinite (no "range" in the JSON)
    glm::dvec3 direction{0.0, 0.0, -1.0}, position{0.0};
    double inner_cone = 0.0, outer_cone = 0.7853981633974483;
    std::optional<glm::dmat4> planar;  ///< "planar.matrix" when present and not null
    std::vector<SidecarMap> maps;
};

struct ShadowSidecar {
    std::string generator, scene;
    std::vector<SidecarLight> lights;
};

/// Parses shadowbake's sidecar. Errors: InputInvalid naming the offending field (malformed JSON,
/// no "lights" array, a light type other than directional/point/spot, matrices that are not
/// 16 numbers, sizes outside 1..32768). No path is set.
Result<ShadowSidecar> parseShadowSidecar(std::string_view text);

}  // namespace probe
