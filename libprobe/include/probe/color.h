// SPDX-License-Identifier: Apache-2.0
// Colour spaces through OpenColorIO. The only file that includes OpenColorIO is color.cpp.
// Config: $OCIO when set, else a config built in code with at least ACEScg, ACES2065-1,
// lin_rec709, lin_p3d65, srgb_texture and raw (docs/color.md).
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <probe/error.h>

namespace probe {

/// Names of the colour spaces of the built-in config.
std::vector<std::string> builtinColorSpaces();

/// The serialised built-in config (what `ociocheck` validates; tests/ocio/config.ocio).
std::string builtinConfigText();

/// Converts RGB triples from one colour space to another.
class ColorConverter {
public:
    virtual ~ColorConverter() = default;
    /// In-place conversion of `count` RGB triples (interleaved). Thread-safe.
    virtual void apply(float* rgb, long long count) const = 0;
    /// True when the conversion is the identity (callers may skip apply()).
    virtual bool isIdentity() const = 0;
};

/// A converter from colour space `from` to `to` (names in the active config: $OCIO or built-in).
/// Errors: ErrorCode::InvalidArgument (unknown name, with the list of known names),
/// ErrorCode::InputInvalid ($OCIO config unreadable).
Result<std::unique_ptr<ColorConverter>> makeColorConverter(const std::string& from, const std::string& to);

/// A converter from linear RGB with the given EXR chromaticities (rx ry gx gy bx by wx wy) to the
/// working space `to`. Chromaticities equal (to 1e-4) to Rec.709, AP0 or AP1 map to lin_rec709,
/// ACES2065-1 and ACEScg; any other primaries go through their RGB->XYZ matrix.
Result<std::unique_ptr<ColorConverter>> makeChromaticitiesConverter(const std::array<float, 8>& chromaticities,
                                                                    const std::string& to);

/// The colour-space name that EXR chromaticities denote ("lin_rec709", "ACES2065-1", "ACEScg") or
/// "" for other primaries.
std::string colorspaceForChromaticities(const std::array<float, 8>& chromaticities);

}  // namespace probe
