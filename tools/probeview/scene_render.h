// SPDX-License-Identifier: Apache-2.0
// probeview's scene renderer (docs/probeview.md) and light-depth pass, on a libprobe Scene (world-space
// triangles from probe/gltf_scene.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <probe/error.h>
#include <probe/gltf_scene.h>

#include "image_out.h"
#include "sh_lighting.h"
#include "shadow_set.h"

namespace probe::view {

enum class ShadowFilter { Hard, Pcf3, Pcf5, Poisson };

/// A camera for the view: right-handed GL view (looks down -Z) and projection.
struct ViewCamera {
    glm::dmat4 view{1.0};
    glm::dmat4 projection{1.0};
    std::string description;  ///< "glTF camera 'Main'", "auto-framed", ...
};

/// The glTF camera `name` (a name or an index; "" = the first camera), or, when the scene has
/// none and `name` is empty, or when `name` is "auto", a camera auto-framed on the scene bounds: 40 degrees vertical
/// fov, looking at the bounds centre from the direction `view_from` (default (1, 0.8, 1.4)), the bounding sphere
/// filling the view. The aspect ratio is the image's. Errors: InvalidArgument (camera not found).
Result<ViewCamera> chooseCamera(const Scene& scene, const std::string& name, int width, int height,
                                const glm::dvec3& view_from = {1.0, 0.8, 1.4});

/// Per-material base colour factors (RGB, linear), from Scene::materials (same indices; 0 is
/// the default material, white).
std::vector<glm::dvec3> baseColors(const Scene& scene);

class IblTextures;

struct ViewOptions {
    int width = 1280, height = 720;
    /// Split-sum IBL (docs/probeview.md#split-sum-shading) with each material's metallic and
    /// roughness factors instead of the Lambertian SH pass; not owned, may be null.
    const IblTextures* ibl = nullptr;
    ShadowFilter filter = ShadowFilter::Pcf3;
    /// Vertex normals rebuilt from the triangles: corners at one position average the face
    /// normals within this angle (degrees) of their own; 0 = flat shading.
    double crease_deg = 40.0;
};

/// The linear render and its by-products, row 0 on top.
struct ViewImages {
    RgbImage radiance;            ///< L_out (docs/probeview.md), background 0
    std::vector<float> coverage;  ///< 1 where geometry covers the pixel centre
    std::vector<float> mask;      ///< sum of V_k over the lights (hard filter: 0/1 per light)
    std::vector<float> world;     ///< world position, 3 floats per pixel
    std::vector<float> normal;    ///< shading normal (faces the camera), 3 floats per pixel
};

/// Renders the scene lit by the SH matrices and the lights (V_k from their maps, if any).
/// Needs a current GL context. Errors: InvalidArgument (GL failures).
Result<ViewImages> renderView(const Scene& scene, const std::vector<glm::dvec3>& base_colors, const ShLighting& sh,
                              const std::vector<ShadeLight>& lights, const ViewCamera& camera, const ViewOptions& opt);

/// Renders one light view's depth as shadowbake stores it (docs/probeview.md, --light-depth): Z = -z_view
/// or |p - light| from a perspective-correct varying into an R32F colour target, +inf where
/// empty, rows in the EXR orientation of the map (rowZeroNdcY). No culling.
Result<std::vector<float>> renderLightDepth(const Scene& scene, const ShadowMapInfo& map);

}  // namespace probe::view
