// SPDX-License-Identifier: Apache-2.0
// `probeview --sheet`: the environment, a diffuse sphere lit by the SH matrices, one lit by the
// exact irradiance, and a false-colour relative-error map (docs/conventions.md#errors-where-values-reach-zero) with its
// scale bar.
#pragma once

#include <optional>
#include <string>

#include <probe/error.h>
#include <probe/image_io.h>

#include "image_out.h"
#include "sh_lighting.h"

namespace probe::view {

struct SheetOptions {
    int panel = 256;            ///< sphere panel size in pixels (the environment is 2x1 panels)
    std::optional<double> ev;   ///< exposure; unset: auto (mean E/pi of the SH sphere -> 0.18)
    bool compute_exact = true;  ///< without an exact map: compute E exactly from the environment
};

/// Measured SH-vs-exact agreement on the sphere's covered pixels (luminance,
/// docs/conventions.md#errors-where-values-reach-zero).
struct SheetStats {
    double mean_rel = 0.0, max_rel = 0.0;
    long long pixels = 0;
    double ev = 0.0;    ///< the exposure used for the PNG
    int prefilter = 0;  ///< prefilter of the computed exact irradiance (0: not computed)
};

/// Builds the sheet. `env`: the environment map and its layout; `exact`: an irradiance map (any
/// layout libprobe reads, world frame) or nullptr, in which case (unless opt.compute_exact is
/// false) E is computed at each sphere pixel's normal by libprobe's exact convolution of `env`
/// (frame: sh.transform), prefiltered by ceil(sqrt(texels / 65536)). The environment panel is the map resampled to a
/// glTF lat-long (bilinear in the source image). Needs a current GL context. Errors: InvalidArgument (GL failures),
/// InputInvalid (empty images).
Result<RgbImage> renderSheet(const Image& env, const EnvLayout& env_layout, const ShLighting& sh, const Image* exact,
                             const EnvLayout* exact_layout, const SheetOptions& opt, SheetStats& stats);

/// Bilinear lookup of an environment image in world direction d (layout frame = world frame),
/// via probe::directionToPixel; latlong wraps horizontally, other layouts clamp.
glm::dvec3 sampleEnv(const Image& img, const EnvLayout& layout, const glm::dvec3& d);

}  // namespace probe::view
