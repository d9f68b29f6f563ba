// SPDX-License-Identifier: Apache-2.0
// `probeview --sheet`: the environment, a diffuse sphere lit by the SH matrices, one lit by the
// exact irradiance, and a false-colour relative-error map (docs/conventions.md#errors-where-values-reach-zero) with its
// scale bar; with a sun in the SH document, SH alone, SH + sun and exact, with both errors
// (docs/probeview.md#the-sheet-with-a-sun).
#pragma once

#include <optional>
#include <string>

#include <probe/error.h>
#include <probe/image_io.h>
#include <probe/parallel.h>

#include "image_out.h"
#include "sh_lighting.h"

namespace probe::view {

struct SheetOptions {
    int panel = 256;            ///< sphere panel size in pixels (the environment is 2x1 panels)
    std::optional<double> ev;   ///< exposure; unset: auto (mean E/pi of the SH sphere -> 0.18)
    bool compute_exact = true;  ///< without an exact map: compute E exactly from the environment
    ExecOptions exec;           ///< of the exact convolution: its progress is per sphere normal
};

/// Relative error of luminance against the exact irradiance over the sphere's covered pixels
/// (docs/conventions.md#errors-where-values-reach-zero).
struct SheetError {
    double mean_rel = 0.0, max_rel = 0.0;
};

/// Measured agreement with the exact irradiance. Without a sun in the SH document `sh` is the SH
/// vs exact; with one (docs/probeview.md#the-sheet-with-a-sun) `sh` is the residual's SH alone
/// and `sh_sun` the residual's SH plus the sun's disc (probe::sunIrradiance).
struct SheetStats {
    SheetError sh, sh_sun;
    bool has_sun = false;
    long long pixels = 0;  ///< covered sphere pixels compared (0: no exact irradiance)
    double ev = 0.0;       ///< the exposure used for the PNG
    int prefilter = 0;     ///< prefilter of the computed exact irradiance (0: not computed)
};

/// The errors as one line for the note on stderr (docs/probeview.md#the-sheet-with-a-sun):
/// "SH vs exact on N sphere pixels: mean rel A, max rel B", with a sun "SH alone vs exact on N
/// sphere pixels: mean rel A, max rel B; SH + sun vs exact: mean rel C, max rel D" (%.6g).
std::string sheetNote(const SheetStats& stats);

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
