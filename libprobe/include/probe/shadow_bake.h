// SPDX-License-Identifier: Apache-2.0
// Shadow-map baking (docs/shadowbake.md): light selection, light views and their fitting, cascades, the
// shadow matrices, the recommended biases, moments, planar projection shadows, and the JSON
// sidecar. shadowbake's main() is a thin front end over bakeShadows().
//
// Conventions (docs/shadowbake.md has the long form):
//   - view: right-handed, the light looks down −Z. Node lights take their axes from the node's
//     world rotation (+X, +Y, −Z; Gram–Schmidt from −Z, then +X); command-line lights use
//     up = +Y, or +Z when |forward·Y| > 0.99 (glm::lookAt).
//   - projection: OpenGL (clip z ∈ [−1, 1]); glm::ortho / glm::perspective.
//   - Z: −z_view (directional, cascade, spot maps) or |p − light| (cube faces); +inf = empty.
//   - shadowMatrix S: q = S·p, (u, v) = q.xy / q.w with v = 0 at EXR row 0, the depth to compare
//     with Z is q.z (orthographic: q.w = 1; spot: q.z = q.w = −z_view).
//   - Bias: compare depth(p′) − (constant + slope · s(p) · min(tanθ, 10)) with the map, where
//     p′ = p + n · normal · s(p); s = texelWorldSize, or texelWorldSizePerMetre · depth.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <probe/error.h>
#include <probe/scene.h>
#include <probe/exr_image.h>
#include <probe/parallel.h>
#include <probe/shadow_raster.h>
#include <probe/shadow_sidecar.h>

namespace probe {

/// Moment channels written beside Z.
enum class MomentsMode { None, Vsm, Esm };

/// Everything that decides the maps (the CLI options of docs/shadowbake.md).
struct BakeOptions {
    int size = 2048;                      ///< N: every map, cube face and cascade is N×N
    std::string light = "all";            ///< scene lights: a name, a KHR_lights_punctual index, or "all"
    std::optional<SceneLight> cli_light;  ///< replaces the scene's lights (node = -1)
    std::string camera;                   ///< glTF camera name or index for cascades ("" = none)
    int cascades = 0;                     ///< 0 = one map fitted to the scene (1 when `camera` is set)
    double split_lambda = 0.5;            ///< practical split scheme weight (1 = logarithmic)
    double aspect = 1.777;                ///< for cameras without aspectRatio
    CullMode cull = CullMode::None;
    MomentsMode moments = MomentsMode::None;
    double moments_blur = 1.0;         ///< VSM Gaussian sigma in texels (0 = none)
    double esm_exponent = 80.0;        ///< ESM c, at most 88 (exp(88) < FLT_MAX)
    std::optional<glm::dvec4> planar;  ///< plane (A, B, C, D) for planar projection shadows
    /// The maps' EXR compression: lossless only (docs/shadowbake.md#compression).
    ExrCompression compression = ExrCompression::Zip;
    std::string prefix = "out";  ///< OUT_PREFIX; map file k is PREFIX_<light>_n<node>[...].exr
    std::string scene_name;      ///< the "scene" field of the JSON (usually the file name)
};

/// Whether shadow maps may be written with `c`: every compression that keeps float depth bit for
/// bit, i.e. all but pxr24 (docs/shadowbake.md#compression).
inline bool losslessOnDepth(ExrCompression c) { return c != ExrCompression::Pxr24; }

/// One planned map.
struct MapPlan {
    std::size_t light = 0;  ///< index into the selected lights
    std::string file;       ///< target path (PREFIX-based)
    RasterView raster;
    double near_plane = 0.0, far_plane = 0.0;
    int face = -1;  ///< 0..5 for cube faces
    int cascade = -1;
    double split_near = 0.0, split_far = 0.0;
    bool radial = false;
    double texel_world_size = 0.0;            ///< directional/cascade: metres per texel
    double texel_world_size_per_metre = 0.0;  ///< spot/point: metres per texel per metre of depth
    double bias_constant = 0.0, bias_slope = 0.0, bias_normal = 0.0;
};

/// Recommended bias constants, the same for every map kind (in metres, texels, texels).
struct BiasRecommendation {
    double constant_per_far = 8.0 / 16777216.0;  ///< × far: 8 float32 ulps of the farthest depth
    double slope = 1.0;  ///< ≥ √2/2: a texel centre is at most half a diagonal from any covered point
    double normal = 0.5;
};

/// The lights to bake: the command-line light, or the scene's lights selected by `options.light`.
/// Errors: InputInvalid when there is none (hint ErrorHint::Light), or none matches
/// `options.light` (the message lists the scene's lights; hint ErrorHint::LightNotFound).
Result<std::vector<SceneLight>> selectLights(const Scene& scene, const BakeOptions& options);

/// The view matrix of a light (see the conventions above); `eye` is its world position.
glm::dmat4 lightViewMatrix(const SceneLight& light);

/// Plans every map of the selected lights: views, projections fitted to the scene (or to the
/// cascades of `options.camera`), near/far, texel sizes, biases and file names.
/// Errors: InvalidArgument (bad size, cascades without camera, camera not found, ...),
/// InputInvalid (a degenerate fit, e.g. every vertex at the light position).
Result<std::vector<MapPlan>> planShadowMaps(const Scene& scene, const std::vector<SceneLight>& lights,
                                            const BakeOptions& options);

/// S for a map (docs/shadowbake.md). For cube faces the same construction is used for worldToNDC.
glm::dmat4 shadowMatrix(const MapPlan& plan);

/// M = (P·L) I − L Pᵀ, P negated when P·L < 0; std::nullopt when P·L = 0 (light on the plane).
std::optional<glm::dmat4> planarShadowMatrix(const glm::dvec4& plane, const SceneLight& light);

/// Renders one planned map to its EXR (Z, moments, attributes).
Result<ExrImage> renderShadowMap(const Scene& scene, const MapPlan& plan, const BakeOptions& options,
                                 const ExecOptions& exec = {});

/// Bakes everything: plans, renders each map and hands it to `sink` (which writes it; the
/// image is freed afterwards), then returns the JSON sidecar (ShadowSidecar::toText() is what
/// shadowbake writes). `exec.progress` is called with (done, total) in thousandths of a map: as
/// each map's bands are rasterised and after each map.
/// Errors: those of the steps above and whatever `sink` returns.
Result<ShadowSidecar> bakeShadows(const Scene& scene, const BakeOptions& options, const ExecOptions& exec,
                                  const std::function<Status(const MapPlan&, const ExrImage&)>& sink);

/// The sidecar entry of a planned map (what bakeShadows() lists for it).
ShadowSidecarMap shadowSidecarMap(const MapPlan& plan, const BakeOptions& options);

/// A command-line light (node = -1), named "sun" when directional, else by its kind;
/// `direction` is where the light travels (ignored for points), `outer_cone` in radians (spots).
SceneLight commandLineLight(LightKind type, const glm::dvec3& position, const glm::dvec3& direction,
                            double outer_cone = 0.7853981633974483);

/// File-name part of a light: its name with only [A-Za-z0-9._-] kept ("light<k>" if empty).
std::string sanitizedLightName(const SceneLight& light, std::size_t k);

}  // namespace probe
