// SPDX-License-Identifier: Apache-2.0
// Irradiance environment maps: the cosine-lobe convolution of an environment, two ways.
//
//   SH method     E(n) = sum_{l <= order} sum_m A_l h_l L_lm Y_lm(n)   (Ramamoorthi & Hanrahan
//                 2001, "An Efficient Representation for Irradiance Environment Maps"), evaluated
//                 at every output texel centre. A_l and the basis are those of sh.h.
//   exact method  E(n) = integral over the sphere of L(w) max(0, n.w) dw, summed over every input
//                 texel at full resolution (the ground truth of this project), optionally with an
//                 energy-preserving prefilter for large inputs.
//
// Frame: every direction is in the glTF world frame (docs/conventions.md#world-frame). An input texel's direction is
// the direction its light arrives from (envmap_layout.h); an output texel of direction n stores the irradiance of a
// surface whose normal is n.
//
// Units: E is irradiance for radiance in the working space (a white furnace of radiance 1 gives
// pi), or E/pi with IrradianceNormalization::EOverPi (the outgoing radiance of a white
// Lambertian surface: what a shader multiplies by albedo).
//
// Quadrature of the exact method (docs/irradiance.md): a texel i is a sample (a_i, w_i) with
// w_i = L_i Omega_i and a_i the texel's mean direction (1/Omega_i) * integral of w over the texel,
// so sum_i w_i max(0, n.a_i) is the exact integral of the piecewise-constant map for every texel
// not crossed by the terminator n.w = 0. For gltf lat-long inputs a_i is computed in closed form;
// for the other layouts a_i is the texel-centre direction (an O(h^2) quadrature error per texel,
// h the texel's angular size).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <probe/envmap_layout.h>
#include <probe/error.h>
#include <probe/parallel.h>
#include <probe/sh.h>

namespace probe {

/// What an irradiance map stores: E (default) or E/pi.
enum class IrradianceNormalization { E, EOverPi };

/// "E" or "E/pi" (the value of the EXR attribute `irradianceNormalization`).
std::string_view normalizationName(IrradianceNormalization n);
std::optional<IrradianceNormalization> parseNormalization(std::string_view name);

/// An environment-shaped float image: `layout` (validated) and RGB interleaved pixels of all its
/// images concatenated (imageCount(layout) * width * height * 3 floats, row 0 on top).
/// Texels that are not part of the map (empty cross cells, outside a disk) hold 0.
struct IrradianceMap {
    EnvLayout layout;
    std::vector<float> rgb;
};

/// One direction per texel of `layout` (all images, row-major), plus each texel's solid angle
/// (0 for texels outside the map). Precondition: validateLayout(layout) ok.
void layoutDirections(const EnvLayout& layout, std::vector<glm::dvec3>& dirs, std::vector<double>& solid_angles);

// ---------------------------------------------------------------------------------------------
// SH method

/// E(n) = sum_{l <= radiance.order} A_l L_lm Y_lm(n) for one normal (unit length). The radiance
/// coefficients are used as given (apply a window beforehand with applyWindow()).
glm::dvec3 shIrradiance(const ShCoeffs& radiance, const glm::dvec3& n);

/// The SH irradiance map: shIrradiance() at every texel centre of `out`, divided by pi for
/// EOverPi, stored as float. Deterministic; parallel over rows.
/// Errors: InvalidArgument (layout invalid, order outside 0..kMaxShOrder, coefficient count not
/// shCoeffCount(order)), NonFinite (a coefficient is NaN/Inf).
Result<IrradianceMap> shIrradianceMap(const ShCoeffs& radiance, const EnvLayout& out,
                                      IrradianceNormalization norm = IrradianceNormalization::E,
                                      const ExecOptions& exec = {});

// ---------------------------------------------------------------------------------------------
// Exact method

/// The input environment reduced to cosine-kernel samples (structure of arrays, float for the
/// SIMD inner loop): sample k contributes w_k * max(0, n . a_k) to E(n).
struct CosineSamples {
    std::vector<float> ax, ay, az;  ///< mean direction of the texel or block (|a| <= 1), world frame
    std::vector<float> wr, wg, wb;  ///< radiance times solid angle, per channel (sr * radiance)
    long long input_texels = 0;     ///< texels with solid angle > 0 in the input
    long long bright_texels = 0;    ///< texels kept at full resolution by the prefilter
    glm::dvec3 energy{0.0};         ///< sum of w (preserved exactly by the prefilter, to rounding)
    size_t size() const { return ax.size(); }
};

struct ExactOptions {
    /// Prefilter factor N >= 1: blocks of N x N texels of each image become one sample (its
    /// summed L*Omega at the block's luminance-weighted mean direction), except texels brighter
    /// than bright_factor x the mean luminance, which stay individual samples. 1 = full resolution.
    int prefilter = 1;
    double bright_factor = 100.0;
    NonfinitePolicy nonfinite = NonfinitePolicy::Error;  ///< Zero: NaN/Inf texels count as 0
    glm::dmat3 transform{1.0};                           ///< d_world = transform * d_layout for the input's directions
};

/// Builds the samples of an input map (all its images concatenated, RGB interleaved).
/// Errors: InvalidArgument (layout invalid, prefilter < 1), NonFinite (NaN/Inf texel under the
/// Error policy; the message gives the count and the first position).
Result<CosineSamples> cosineSamples(const EnvLayout& in, const float* rgb, const ExactOptions& opt = {});

/// E(n_k) = sum_i w_i max(0, n_k . a_i) for every normal (unit length), in double, over a
/// hierarchy of sample blocks (docs/irradiance.md#exact-method): blocks entirely above n_k's
/// horizon add n_k . sum(w a), blocks entirely below add nothing, only blocks the horizon crosses
/// are summed sample by sample; neighbouring normals are walked in groups, one SIMD lane each.
/// Equal to the full sum up to the order of double additions; a normal's result is bit-identical
/// for any thread count and whatever the other normals. Parallel over groups; reports progress
/// (done/total normals) through exec.progress from the calling thread.
std::vector<glm::dvec3> exactIrradiance(const CosineSamples& samples, const std::vector<glm::dvec3>& normals,
                                        const ExecOptions& exec = {});

/// The same sum over every (normal, sample) pair: the reference of exactIrradiance(). The inner
/// loop runs in float over fixed chunks of samples whose partial sums are added in double, in
/// sample order (~1e-7 relative to the largest value); bit-identical for any thread count.
std::vector<glm::dvec3> exactIrradianceFullSum(const CosineSamples& samples, const std::vector<glm::dvec3>& normals,
                                               const ExecOptions& exec = {});

/// The memory exactIrradianceMap() needs at least for an input of layout `in` (its pixels
/// included, 12 bytes a texel) and an output `out`: per input texel 12 + 32 (direction and solid
/// angle) + 24 / prefilter^2 (the samples) bytes, per output texel 100 bytes
/// (docs/irradiance.md#memory). Bright texels that the prefilter keeps add 24 bytes each.
long long exactIrradianceBytes(const EnvLayout& in, const EnvLayout& out, int prefilter = 1);

/// The exact irradiance map of `out` (texel centres) for an input map.
/// Errors: those of cosineSamples(); InvalidArgument for an invalid output layout.
Result<IrradianceMap> exactIrradianceMap(const EnvLayout& in, const float* rgb, const EnvLayout& out,
                                         IrradianceNormalization norm = IrradianceNormalization::E,
                                         const ExactOptions& opt = {}, const ExecOptions& exec = {});

// ---------------------------------------------------------------------------------------------
// Comparison (docs/conventions.md#errors-where-values-reach-zero)

/// Error of A against the reference B over the texels with solid angle > 0:
/// rel = |A - B| / max(|B|, eps), eps = 1e-3 * mean|B| (solid-angle weighted mean);
/// mean_rel is the solid-angle-weighted mean of rel, max_rel its maximum;
/// rel_l2 = sqrt(sum Omega (A-B)^2 / sum Omega B^2); max_rel_to_max = max|A-B| / max|B|.
struct ErrorStats {
    double mean_rel = 0.0;
    double max_rel = 0.0;
    double rel_l2 = 0.0;
    double max_rel_to_max = 0.0;
};

/// Per channel (R, G, B) and for Rec.709 luminance Y = 0.2126 R + 0.7152 G + 0.0722 B.
struct IrradianceComparison {
    ErrorStats r, g, b, luminance;
};

/// Compares two maps of the same layout and size.
/// Errors: InvalidArgument (layouts or sizes differ, layout invalid).
Result<IrradianceComparison> compareIrradiance(const IrradianceMap& a, const IrradianceMap& reference);

}  // namespace probe
