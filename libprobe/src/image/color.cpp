// SPDX-License-Identifier: Apache-2.0
// color.h in libprobe: the pure colour maths (named chromaticities, the RGB -> Rec.709 matrix of
// other primaries) and the loader of the OpenColorIO plugin `probe_ocio` (ocio_plugin.cpp),
// dlopen()ed the first time a conversion needs OpenColorIO. libprobe itself never links
// OpenColorIO. See docs/color.md.
#include <probe/color.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <string>

#include "image/ocio_api.h"
#include "core/plugin_loader.h"

namespace probe {
namespace detail {
namespace {

// Chromaticities closer than this (in xy) to a named set denote that set (color.h).
constexpr double kChromaticityMatchTolerance = 1e-4;

// Bradford chromatic adaptation from white point (x, y) `from` to `to`.
glm::dmat3 bradford(double from_x, double from_y, double to_x, double to_y) {
    // Bradford cone response matrix (Lam 1985), rows written as columns for glm.
    const glm::dmat3 m = glm::transpose(glm::dmat3(0.8951, 0.2664, -0.1614,  //
                                                   -0.7502, 1.7135, 0.0367,  //
                                                   0.0389, -0.0685, 1.0296));
    auto xyz = [](double x, double y) { return glm::dvec3(x / y, 1.0, (1.0 - x - y) / y); };
    const glm::dvec3 src = m * xyz(from_x, from_y);
    const glm::dvec3 dst = m * xyz(to_x, to_y);
    const glm::dmat3 gain(glm::dvec3(dst.x / src.x, 0, 0), glm::dvec3(0, dst.y / src.y, 0),
                          glm::dvec3(0, 0, dst.z / src.z));
    return glm::inverse(m) * gain * m;
}

bool matches(const std::array<float, 8>& c, const std::array<double, 8>& ref) {
    for (size_t i = 0; i < 8; ++i) {
        if (!(std::abs(static_cast<double>(c[i]) - ref[i]) <= kChromaticityMatchTolerance)) return false;
    }
    return true;
}

// --- the plugin ---------------------------------------------------------------------------

using OcioPlugin = CppPlugin<OcioApi>;

CppPluginLoader<OcioApi> g_ocio(kOcioPluginName, "probe_ocio_abi_version", "probe_ocio_api", PROBE_OCIO_ABI_VERSION,
                                "probe_ocio");

const OcioPlugin& ocioPlugin() { return g_ocio.get(); }

Error notBuilt(const OcioPlugin& pl) {
    return makeError(ErrorCode::NotBuilt,
                     "colour conversion needs the probe_ocio plugin (OpenColorIO), which was not found (" + pl.failure +
                         "; set PROBE_PLUGIN_PATH)");
}

// --- identities that need no OpenColorIO --------------------------------------------------

class IdentityConverter final : public ColorConverter {
public:
    void apply(float*, long long) const override {}
    bool isIdentity() const override { return true; }
};

// True when `from` -> `to` is known to be the identity without asking OpenColorIO: the same
// name, $OCIO unset (or empty), and a canonical name of the built-in config (a unit test checks
// each is one). Anything else (aliases, other configs, unknown names) goes to the plugin.
bool builtinIdentity(const std::string& from, const std::string& to) {
    if (from != to) return false;
    if (const char* env = std::getenv("OCIO"); env && *env) return false;
    for (const char* name : kBuiltinIdentitySpaces)
        if (from == name) return true;
    return false;
}

}  // namespace

const OcioApi* ocioApi() { return ocioPlugin().api; }

bool ocioPluginLoaded() { return g_ocio.loaded(); }

}  // namespace detail

std::vector<std::string> builtinColorSpaces() {
    const detail::OcioPlugin& pl = detail::ocioPlugin();
    if (!pl.api) return {};
    return pl.api->builtin_color_spaces();
}

std::string builtinConfigText() {
    const detail::OcioPlugin& pl = detail::ocioPlugin();
    if (!pl.api) return {};
    return pl.api->builtin_config_text();
}

Result<std::unique_ptr<ColorConverter>> makeColorConverter(const std::string& from, const std::string& to) {
    if (detail::builtinIdentity(from, to))
        return std::unique_ptr<ColorConverter>(std::make_unique<detail::IdentityConverter>());
    const detail::OcioPlugin& pl = detail::ocioPlugin();
    if (!pl.api) return detail::notBuilt(pl);
    return pl.api->make_color_converter(from, to);
}

std::string colorspaceForChromaticities(const std::array<float, 8>& chromaticities) {
    if (detail::matches(chromaticities, detail::kRec709Chromaticities)) return "lin_rec709";
    if (detail::matches(chromaticities, detail::kAp0Chromaticities)) return "ACES2065-1";
    if (detail::matches(chromaticities, detail::kAp1Chromaticities)) return "ACEScg";
    return {};
}

Result<std::unique_ptr<ColorConverter>> makeChromaticitiesConverter(const std::array<float, 8>& chromaticities,
                                                                    const std::string& to) {
    if (std::string named = colorspaceForChromaticities(chromaticities); !named.empty()) {
        return makeColorConverter(named, to);
    }
    // Other primaries: RGB -> XYZ (file white), Bradford to D65, XYZ -> linear Rec.709, then the
    // config's lin_rec709 -> `to` (in the plugin).
    std::array<double, 8> c{};
    for (size_t i = 0; i < 8; ++i) c[i] = chromaticities[i];
    for (size_t i = 0; i < 8; i += 2) {
        if (!std::isfinite(c[i]) || !std::isfinite(c[i + 1]) || !(c[i + 1] > 1e-6)) {
            return makeError(ErrorCode::InputInvalid,
                             "EXR chromaticities are degenerate (a y coordinate is zero, negative or not finite)");
        }
    }
    // Twice the area of the primaries' triangle in xy: (near) zero means collinear primaries.
    const double area2 = (c[2] - c[0]) * (c[5] - c[1]) - (c[4] - c[0]) * (c[3] - c[1]);
    if (!(std::abs(area2) > 1e-6)) {
        return makeError(ErrorCode::InputInvalid, "EXR chromaticities are degenerate (the primaries are collinear)");
    }
    const auto& rec709 = detail::kRec709Chromaticities;
    const glm::dmat3 m = glm::inverse(detail::rgbToXyz(rec709)) * detail::bradford(c[6], c[7], rec709[6], rec709[7]) *
                         detail::rgbToXyz(c);
    for (int col = 0; col < 3; ++col) {
        for (int row = 0; row < 3; ++row) {
            if (!std::isfinite(m[col][row])) {
                return makeError(ErrorCode::InputInvalid,
                                 "EXR chromaticities are degenerate (the white point cannot be made of the primaries)");
            }
        }
    }
    const detail::OcioPlugin& pl = detail::ocioPlugin();
    if (!pl.api) return detail::notBuilt(pl);
    return pl.api->make_matrix_converter(m, to);
}

}  // namespace probe
