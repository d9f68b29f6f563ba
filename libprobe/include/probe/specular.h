// SPDX-License-Identifier: Apache-2.0
// Specular image-based lighting: GGX-prefiltered radiance cube mip chains and BRDF lookup
// tables (docs/specular.md; error bounds in docs/specular.md#error-bounds).
//
//   Level k of N (0 <= k < N) has perceptual roughness r = k/(N-1) and alpha = r^2 (N = 1: r = 0).
//   Level 0 is the source box-filtered to the cube: each texel holds the mean radiance of the
//   source over the texel's solid angle. A texel of level k >= 1 with centre direction w holds
//
//     P(w) = integral L(l) D(h) (w.l)+ dl / integral D(h) (w.l)+ dl,  n = v = w,
//     h = normalize(w + l),  D(h) = alpha^2 / (pi ((w.h)^2 (alpha^2 - 1) + 1)^2)
//
//   (GGX, Walter et al. 2007; the split-sum radiance of Karis 2013, "Real Shading in Unreal
//   Engine 4"), with the source taken as constant over each of its texels. Since w.h =
//   cos(theta/2) for theta = angle(w, l), the kernel depends on w.l only.
//
// Cube faces: GL order +X -X +Y -Y +Z -Z and orientation (envmap_layout.h); face f of a level of
// size n is n x n RGB texels, row 0 on top; faces are stored one after another.
//
// BRDF lookup tables: texel (i, j) of a size x size table holds the value at n.v = (i + 0.5)/size,
// perceptual roughness r = (j + 0.5)/size, alpha = r^2, row j = 0 first.
//   Ggx              (A, B) with F0 A + B = the split-sum specular integral (Karis 2013):
//                    A = E[(1 - Fc) G_vis], B = E[Fc G_vis], Fc = (1 - v.h)^5, G_vis =
//                    G(n.v, n.l) (v.h) / ((n.h)(n.v)), Smith-Schlick G with k = alpha/2.
//   GgxMultiscatter  Filament's DFG terms: (E[Fc G_vis], E[G_vis]) with the height-correlated
//                    Smith G (Heitz 2014), for f0 (y - x) + x and the multiple-scattering
//                    compensation 1 + f0 (1/y - 1).
//   Charlie          the sheen term integral D_charlie(h) V_neubelt (n.l) dl in the first channel,
//                    0 in the second (Estevez & Kulla 2017, Neubelt & Pettineo 2013;
//                    docs/specular.md#lookup-tables---lut).
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <probe/envmap_layout.h>
#include <probe/error.h>
#include <probe/parallel.h>
#include <probe/sh.h>

namespace probe {

/// One level of a cube mip chain: six faces of size x size RGB floats.
struct CubeLevel {
    int size = 0;
    double roughness = 0.0;  ///< perceptual roughness r
    double alpha = 0.0;      ///< r^2
    std::vector<float> rgb;  ///< 6 * size * size * 3 floats, face-major, row 0 on top
    float* face(int f) { return rgb.data() + size_t(f) * size * size * 3; }
    const float* face(int f) const { return rgb.data() + size_t(f) * size * size * 3; }
};

struct SpecularOptions {
    int size = 256;  ///< face size of level 0: a power of two
    int levels = 0;  ///< 0 = down to a 16 x 16 last level (1 level below 16)
    NonfinitePolicy nonfinite = NonfinitePolicy::Error;
    double clamp_max = 0.0;     ///< > 0: radiance clamped to this (and +Inf under Clamp)
    glm::dmat3 transform{1.0};  ///< d_world = transform * d_layout (frameTransform())
    /// Quadrature refinement: a cube texel of angular radius rho at angle theta from the lobe
    /// centre is used whole when rho <= accuracy * max(lobe width, theta - rho)
    /// (docs/specular.md#quadrature). Smaller is more accurate and slower.
    double accuracy = 0.12;
    /// When not empty: the GGX alpha of each level instead of r = k/(N-1) (its size is the level
    /// count; `levels` must then be 0 or the same). alpha = 0 gives the box filter of level 0;
    /// alpha may exceed 1 (Babylon.js .env levels, docs/specular.md#babylon-env). Each level's
    /// roughness is reported as sqrt(alpha).
    std::vector<double> level_alpha;
    ExecOptions exec;  ///< progress counts output texels
};

/// The default level count for a face size: log2(size / 16) + 1, at least 1.
int defaultSpecularLevels(int size);

/// Checks size (a power of two, 1..16384) and levels (1..log2(size) + 1; 0 = default).
/// Errors: InvalidArgument with a message naming the value and what is allowed.
Status validateSpecularSize(int size, int levels);

/// Perceptual roughness of level k of n: k / (n - 1), 0 for n = 1.
double levelRoughness(int k, int n);

/// The prefiltered mip chain of an environment (layout + RGB of all its images concatenated, as
/// readEnvironmentFile() gives it). Level k has face size size >> k.
/// Deterministic for any exec.threads. Peak memory: the result plus about 100 bytes per texel
/// of the internal base cube (docs/specular.md#quadrature).
/// Errors: InvalidArgument (layout, size or levels invalid), NonFinite (NaN/Inf texel under the
/// Error policy; the message gives the count and the first texel).
Result<std::vector<CubeLevel>> prefilterSpecular(const EnvLayout& layout, const float* rgb, const SpecularOptions& opt);

/// The normalised GGX kernel of the prefilter as a function of c = w.l (for tests and
/// documentation): D(cos(theta/2)) max(c, 0) with cos^2(theta/2) = (1 + c)/2.
double specularKernel(double c, double alpha);

// ---------------------------------------------------------------------------------------------
// BRDF lookup tables

enum class BrdfLutKind { Ggx, GgxMultiscatter, Charlie };
std::string_view brdfLutKindName(BrdfLutKind kind);
std::optional<BrdfLutKind> parseBrdfLutKind(std::string_view name);

struct BrdfLut {
    BrdfLutKind kind = BrdfLutKind::Ggx;
    int size = 0;
    std::vector<float> rg;  ///< size * size * 2 floats, row j = roughness (j + 0.5)/size
};

/// One LUT value (two channels) at n.v and perceptual roughness r, by deterministic
/// importance-sampled quadrature with `samples` points (docs/specular.md#lookup-tables---lut).
glm::dvec2 brdfLutValue(BrdfLutKind kind, double n_dot_v, double roughness, int samples = 16384);

/// The whole table. Errors: InvalidArgument (size outside 1..4096).
Result<BrdfLut> brdfLut(BrdfLutKind kind, int size, const ExecOptions& exec = {});

}  // namespace probe
