// SPDX-License-Identifier: Apache-2.0
// Private: the seam between libprobe (color.cpp) and the OpenColorIO plugin `probe_ocio`
// (ocio_plugin.cpp), plus the small colour maths both sides use.
//
// probe_ocio.so is a MODULE linking OpenColorIO; libprobe dlopen()s it (plugin_loader.h) the
// first time a conversion needs OpenColorIO, so that a process projecting a file that already is
// in the working space never maps libOpenColorIO (≈4 ms of loader time per process here).
//
// The seam is C++, not C: the plugin is always built by the same build as libprobe (same
// compiler, same libstdc++), so std::string, probe::Result and ColorConverter objects cross it.
// Two checks guard against a stale or foreign plugin: `probe_ocio_abi_version()` must equal
// PROBE_OCIO_ABI_VERSION and OcioApi::build_id (compiler version and libstdc++ date) must equal
// the loader's kPluginBuildId (plugin_loader.h). The plugin is never unloaded, so converters it
// made (whose vtables live in it) stay valid for the life of the process.
#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <probe/color.h>
#include <probe/error.h>

#include "core/plugin_loader.h"

/// Bumped whenever OcioApi or the meaning of one of its functions changes.
#define PROBE_OCIO_ABI_VERSION 1

namespace probe::detail {

/// The plugin's file name.
constexpr const char* kOcioPluginName = "probe_ocio.so";

/// The plugin's functions (the implementations of color.h that need OpenColorIO). Every one
/// catches OpenColorIO's exceptions and returns them as errors; all are thread-safe.
struct OcioApi {
    int abi_version;       ///< PROBE_OCIO_ABI_VERSION of the plugin
    const char* build_id;  ///< kPluginBuildId of the plugin (plugin_loader.h)
    /// builtinColorSpaces() of color.h.
    std::vector<std::string> (*builtin_color_spaces)();
    /// builtinConfigText() of color.h.
    std::string (*builtin_config_text)();
    /// makeColorConverter() of color.h (active config: $OCIO or built-in).
    Result<std::unique_ptr<ColorConverter>> (*make_color_converter)(const std::string& from, const std::string& to);
    /// The matrix `rec709_from_rgb` (glm column-major: m[col][row]) from the file's RGB to linear
    /// Rec.709, then the active config's lin_rec709 -> `to` (makeChromaticitiesConverter of
    /// color.h for non-named primaries; the matrix is computed and validated by libprobe).
    Result<std::unique_ptr<ColorConverter>> (*make_matrix_converter)(const glm::dmat3& rec709_from_rgb,
                                                                     const std::string& to);
};

/// The plugin's entry points (extern "C", default visibility).
extern "C" {
typedef int (*ProbeOcioAbiVersionFn)(void);
typedef const OcioApi* (*ProbeOcioApiFn)(void);
}

/// Canonical names of the built-in config for which makeColorConverter(name, name) is answered
/// in libprobe (the identity) while $OCIO is unset or empty, without loading the plugin; a unit
/// test checks each is a space of the built-in config whose OpenColorIO processor is a no-op.
constexpr const char* kBuiltinIdentitySpaces[] = {"lin_rec709",  "ACEScg",  "ACES2065-1",   "lin_p3d65",
                                                  "CIE-XYZ-D65", "ACEScct", "srgb_texture", "raw"};

/// Loads the plugin if needed; nullptr when it cannot be loaded (for tests and color.cpp).
const OcioApi* ocioApi();

/// True once the plugin has been loaded into this process.
bool ocioPluginLoaded();

// --- colour maths in double shared by libprobe and the plugin (glm: m[col][row]) --------------

/// Chromaticities (rx ry gx gy bx by wx wy) of the primaries sets libprobe knows.
constexpr std::array<double, 8> kRec709Chromaticities{0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290};
constexpr std::array<double, 8> kAp0Chromaticities{0.7347, 0.2653, 0.0, 1.0, 0.0001, -0.0770, 0.32168, 0.33767};
constexpr std::array<double, 8> kAp1Chromaticities{0.713, 0.293, 0.165, 0.830, 0.128, 0.044, 0.32168, 0.33767};
constexpr std::array<double, 8> kP3D65Chromaticities{0.680, 0.320, 0.265, 0.690, 0.150, 0.060, 0.3127, 0.3290};

/// RGB -> XYZ for the given chromaticities (XYZ relative to their own white, Y_white = 1).
inline glm::dmat3 rgbToXyz(const std::array<double, 8>& c) {
    auto xyz = [](double x, double y) { return glm::dvec3(x / y, 1.0, (1.0 - x - y) / y); };
    const glm::dmat3 primaries(xyz(c[0], c[1]), xyz(c[2], c[3]), xyz(c[4], c[5]));
    const glm::dvec3 scale = glm::inverse(primaries) * xyz(c[6], c[7]);
    return glm::dmat3(primaries[0] * scale.x, primaries[1] * scale.y, primaries[2] * scale.z);
}

}  // namespace probe::detail
