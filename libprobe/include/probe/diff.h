// SPDX-License-Identifier: Apache-2.0
// Semantic comparison of probe's outputs (docs/probediff.md): SH coefficients as irradiance over
// the whole sphere, environment / irradiance maps weighted by texel solid angle, and shadow-map
// sets (the set of maps, their matrices and the depth of every texel). Plain data in, a report
// out: no file is read here (probediff reads the files and picks the kind).
//
// In every comparison B is the reference: relative errors are relative to B.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <probe/envmap_layout.h>
#include <probe/error.h>
#include <probe/irradiance.h>
#include <probe/sh_document.h>
#include <probe/shadow_sidecar.h>

namespace probe {

/// One field on which two inputs disagree in a way that makes their numbers incomparable.
struct ConventionMismatch {
    std::string field;  ///< e.g. "convention.window", "layout", "size"
    std::string a, b;   ///< the two values as text
};

/// Luminance weights of a working space: Rec.709 Y (0.2126, 0.7152, 0.0722) for lin_rec709, the
/// AP1 Y row (0.2722287168, 0.6740817658, 0.0536895174) for ACEScg; nullopt for others.
std::optional<glm::dvec3> luminanceWeights(std::string_view working_space);

// ---------------------------------------------------------------------------------------------
// SH coefficients (shproject's --format json)

/// Irradiance difference of one channel (or luminance) over the unit sphere, with
/// dE(n) = E_A(n) - E_B(n) = sum_lm A_l (L^A_lm - L^B_lm) Y_lm(n).
struct ShSphereDiff {
    double max_abs = 0.0;                 ///< max over the sphere of |dE|
    double rms_abs = 0.0;                 ///< sqrt((1/4pi) integral of dE^2): exact, sqrt(sum (A_l dL_lm)^2 / 4pi)
    double max_e = 0.0;                   ///< max over the sphere of E_B (the normaliser)
    double max_rel = 0.0;                 ///< max_abs / max_e (0 when both are 0; +inf when only max_e is <= 0)
    double rms_rel = 0.0;                 ///< rms_abs / max_e
    glm::dvec3 worst_dir{0.0, 0.0, 1.0};  ///< where |dE| = max_abs
    double e_a = 0.0, e_b = 0.0;          ///< E_A and E_B at worst_dir
};

/// Coefficient differences of one band l.
struct ShBandDiff {
    int l = 0;
    glm::dvec3 max_abs_radiance{0.0};  ///< max over m of |L^A_lm - L^B_lm| per channel
    double rms_rel = 0.0;              ///< luminance: sqrt(sum_m (A_l dL_lm)^2 / 4pi) / max E_B (0 for odd l > 1)
};

struct ShDiff {
    /// Non-empty: the two files follow different conventions (frame, basis, index, order,
    /// window, cutoff, working space); nothing else is filled in.
    std::vector<ConventionMismatch> mismatches;
    bool transform_differs = false;  ///< convention.transform differs (not a mismatch: both are world-frame)
    int order = 0;
    /// "exact" (order <= 2: the quadric n^T M n maximised on the sphere through its secular
    /// equation) or "icosphere+refine" (order > 2, docs/probediff.md#sh).
    std::string max_method;
    std::array<ShSphereDiff, 4> channels;  ///< R, G, B, luminance
    std::vector<ShBandDiff> bands;         ///< l = 0..order
};

/// Compares the coefficients of A against the reference B.
/// Errors: InvalidArgument (no radiance, or a coefficient count that is not shCoeffCount(order)).
Result<ShDiff> diffSh(const ShDocument& a, const ShDocument& b);

/// Maximum over the unit sphere of f(n) = sum_lm c_lm Y_lm(n) (c of order <= kMaxShOrder), with
/// its direction: exact for order <= 2, else the best of a 10242-vertex icosphere refined by a
/// local search from its 32 best vertices (docs/probediff.md#sh).
SphereExtremum shMaxOnSphere(const std::vector<double>& c, int order);

// ---------------------------------------------------------------------------------------------
// Environment / irradiance maps

/// Relative error of one channel (or luminance) over the texels with solid angle > 0:
/// rel = |A - B| / max(|B|, eps), eps = 1e-3 * (solid-angle-weighted mean of |B|);
/// texels where A == B count 0, texels where one is NaN/Inf and they differ count +inf.
struct EnvChannelDiff {
    double mean_rel = 0.0;  ///< solid-angle-weighted mean of rel
    double rms_rel = 0.0;   ///< sqrt of the solid-angle-weighted mean of rel^2
    double max_rel = 0.0;
    double percentile_rel = 0.0;          ///< the smallest r with weight(rel <= r) >= percentile * 4 pi-total
    double max_abs = 0.0;                 ///< max |A - B|
    glm::dvec3 worst_dir{0.0, 0.0, 1.0};  ///< direction (layout frame) of the texel with max_rel
    int worst_image = 0, worst_x = 0, worst_y = 0;
    double worst_a = 0.0, worst_b = 0.0;
};

struct EnvDiffOptions {
    double percentile = 0.99;
    glm::dvec3 luminance{0.2126, 0.7152, 0.0722};
};

struct EnvDiff {
    EnvLayout layout;
    long long texels = 0;                    ///< texels with solid angle > 0
    std::array<EnvChannelDiff, 4> channels;  ///< R, G, B, luminance
};

/// Compares two maps of one layout (all images concatenated, RGB interleaved, as IrradianceMap).
/// Errors: InvalidArgument (layout invalid, percentile outside [0, 1]).
Result<EnvDiff> diffEnvironment(const EnvLayout& layout, const float* a, const float* b,
                                const EnvDiffOptions& opt = {});

/// `src` resampled at the texel directions of `dst` (layout frames taken as one frame), bilinear:
/// GL cube layouts on the face grid, a stencil corner beyond a face edge taken from the
/// neighbouring face (so the interpolation error stays O(h^2) across edges); other layouts
/// between pixel centres (lat-long wraps at the seam, exrcube stays on one face, corners outside
/// the map are dropped and the weights renormalised). Texels of `dst` outside its map get 0.
/// Errors: InvalidArgument (an invalid layout).
Result<std::vector<float>> resampleEnvironment(const EnvLayout& src, const float* rgb, const EnvLayout& dst);

// ---------------------------------------------------------------------------------------------
// Prefiltered cube mip chains (specular's KTX2)

/// One level of a cube mip chain: six size x size faces (+X -X +Y -Y +Z -Z), RGB floats,
/// face-major, row 0 on top (the order of KtxCubeLevel), and the level's perceptual roughness
/// (NaN when the file does not state it).
struct CubeChainLevel {
    int size = 0;
    const float* rgb = nullptr;
    double roughness = std::numeric_limits<double>::quiet_NaN();
};

struct CubeDiff {
    /// Non-empty: the chains differ in level count, a level's size or roughness; `levels` is empty.
    std::vector<ConventionMismatch> mismatches;
    std::vector<EnvDiff> levels;  ///< level k compared as a GL cube (Layout::Faces) of its size
};

/// Compares the chain A against the reference B level by level, each level as diffEnvironment
/// compares two cubes. Where both state a level's roughness, the two must agree within 1e-6.
/// Errors: InvalidArgument (a level without data or of size < 1, a bad percentile).
Result<CubeDiff> diffCubeChains(const std::vector<CubeChainLevel>& a, const std::vector<CubeChainLevel>& b,
                                const EnvDiffOptions& opt = {});

// ---------------------------------------------------------------------------------------------
// Shadow maps (shadowbake's sidecar + Z maps)

struct ShadowDiffOptions {
    /// Depth tolerance in world units; nullopt = per map, B's bias.constant (8 float32 ulps of
    /// its far plane, the precision of a shader's depth test).
    std::optional<double> tol_depth;
};

/// One map present in both sets.
struct ShadowMapDiff {
    std::string key;  ///< "<light>[/n<node>][/f<face>|/c<cascade>]"
    std::string file_a, file_b;
    int width = 0, height = 0;
    double tol_depth = 0.0;  ///< the tolerance used for this map
    long long texels = 0;
    long long agree = 0;           ///< both +inf, or both finite with |dZ| <= tol_depth
    long long depth_mismatch = 0;  ///< both finite, |dZ| > tol_depth
    long long covered_a_only = 0;  ///< finite in A, +inf (or NaN) in B
    long long covered_b_only = 0;  ///< finite in B, +inf (or NaN) in A
    double agree_share = 1.0;      ///< agree / texels
    double max_depth_diff = 0.0;   ///< world units, over texels finite in both
    double mean_depth_diff = 0.0;  ///< world units, over texels finite in both
    int worst_x = 0, worst_y = 0;  ///< texel of max_depth_diff
    /// Max |element| difference over view, projection, viewProjection and shadowMatrix, and
    /// the same relative to the largest |element| of B's matrix it occurs in.
    double matrix_max_diff = 0.0, matrix_max_rel = 0.0;
    std::string matrix_worst;                ///< e.g. "shadowMatrix[3][0]" (column, row)
    double near_diff = 0.0, far_diff = 0.0;  ///< |near_A - near_B|, |far_A - far_B|
};

struct ShadowDiff {
    /// Maps of one set only (keys), and lights whose type or planar matrix presence differs.
    std::vector<std::string> only_in_a, only_in_b;
    /// Maps that cannot be compared texel by texel (size or depth kind differ).
    std::vector<ConventionMismatch> mismatches;
    std::vector<ShadowMapDiff> maps;  ///< in A's order
    /// Per light with a planar matrix in both: the max element difference relative to the
    /// largest |element| of B's matrix (key: the light).
    std::vector<std::pair<std::string, double>> planar_max_diff;
};

/// Key of a map: the light's name, its node and the face or cascade (stable across prefixes).
std::string shadowMapKey(const ShadowSidecarLight& light, const ShadowSidecarMap& map);

/// Compares the set A against the reference B. Every ShadowSidecarMap::z must hold width * height
/// values. Errors: InvalidArgument (a z that does not match its size, a negative tol_depth).
Result<ShadowDiff> diffShadows(const ShadowSidecar& a, const ShadowSidecar& b, const ShadowDiffOptions& opt = {});

// ---------------------------------------------------------------------------------------------
// Tolerances (docs/probediff.md#tolerances)

struct DiffTolerances {
    double e = 1e-3;           ///< SH: max |dE| / max E_B; maps: max rel; per channel and luminance
    double matrix = 1e-6;      ///< shadow maps: matrix_max_rel of every map and planar matrix
    double min_agree = 0.999;  ///< shadow maps: least agree_share of every map
};

/// Why a report is outside the tolerances, as one phrase ("" = within them). A report with
/// mismatches is never within them (the caller reports those as not comparable first).
std::string shExcess(const ShDiff& d, const DiffTolerances& tol);
std::string envExcess(const EnvDiff& d, const DiffTolerances& tol);
std::string cubeExcess(const CubeDiff& d, const DiffTolerances& tol);  ///< "level k: ..." of the first level over
std::string shadowExcess(const ShadowDiff& d, const DiffTolerances& tol);

}  // namespace probe
