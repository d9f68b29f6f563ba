// SPDX-License-Identifier: Apache-2.0
// probe_ocio: the OpenColorIO side of color.h, built as a MODULE and dlopen()ed by color.cpp the
// first time a conversion needs OpenColorIO (the only file that includes it). It exports
// `probe_ocio_abi_version` and `probe_ocio_api` (ocio_api.h). See docs/color.md.
//
// The built-in config (OpenColorIO 2.1.2 has no `ocio://` configs) is made in code from the
// library's BuiltinTransforms, so its matrices are OCIO's own ACES ones:
//   reference    ACES2065-1 (AP0, ACES white)
//   ACEScg       BuiltinTransform "ACEScg_to_ACES2065-1"
//   lin_rec709   inverse "UTILITY - ACES-AP1_to_LINEAR-REC709_BFD", then ACEScg -> ACES2065-1
//   lin_p3d65    P3-D65 -> CIE XYZ (D65) matrix computed from the primaries (SMPTE EG 432-1:
//                R 0.680 0.320, G 0.265 0.690, B 0.150 0.060, W 0.3127 0.3290), then inverse
//                "UTILITY - ACES-AP0_to_CIE-XYZ-D65_BFD"
//   CIE-XYZ-D65  inverse "UTILITY - ACES-AP0_to_CIE-XYZ-D65_BFD"
//   srgb_texture the IEC 61966-2-1 piecewise curve as ExponentWithLinearTransform (gamma 2.4,
//                offset 0.055; forward = decode), then lin_rec709
//   ACEScct      BuiltinTransform "ACEScct_to_ACES2065-1" (the compositing_log/color_timing role)
//   raw          data, never converted
// The names (and the aliases added here) follow the ACES CG/studio configs' spellings, so they
// usually also resolve when $OCIO points at one of those (OCIO matches names and aliases
// case-insensitively); alias sets differ between config releases (docs/color.md).
#include "image/ocio_api.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <sstream>
#include <utility>

#include <glm/glm.hpp>

#include <OpenColorIO/OpenColorIO.h>

namespace OCIO = OCIO_NAMESPACE;

namespace probe::detail {
namespace {

// OCIO processes packed images with a `long` width: convert in bounded chunks.
constexpr long long kApplyChunk = 1 << 20;

constexpr const char* kXyzSpace = "CIE-XYZ-D65";

// An OCIO MatrixTransform (row-major 4x4) from a glm 3x3 matrix.
OCIO::MatrixTransformRcPtr matrixTransform(const glm::dmat3& m) {
    double v[16] = {};
    for (int r = 0; r < 3; ++r) {
        // Entries that are zero in exact arithmetic come out as ~1e-17: store them as 0 so the
        // serialised config stays readable and platform-independent.
        for (int c = 0; c < 3; ++c) v[r * 4 + c] = std::abs(m[c][r]) < 1e-15 ? 0.0 : m[c][r];
    }
    v[15] = 1.0;
    auto t = OCIO::MatrixTransform::Create();
    t->setMatrix(v);
    return t;
}

OCIO::BuiltinTransformRcPtr builtin(const char* style, OCIO::TransformDirection dir) {
    auto t = OCIO::BuiltinTransform::Create();
    t->setStyle(style);
    t->setDirection(dir);
    return t;
}

OCIO::ColorSpaceRcPtr makeSpace(const char* name, const char* family, const char* encoding, const char* description,
                                std::initializer_list<const char*> aliases) {
    auto cs = OCIO::ColorSpace::Create(OCIO::REFERENCE_SPACE_SCENE);
    cs->setName(name);
    cs->setFamily(family);
    cs->setEncoding(encoding);
    cs->setDescription(description);
    cs->setBitDepth(OCIO::BIT_DEPTH_F32);
    for (const char* a : aliases) cs->addAlias(a);
    return cs;
}

// The built-in config, made once. Throws OCIO::Exception on an internal inconsistency (caught by
// the callers; validate() guards it in the unit tests and ociocheck in ctest).
OCIO::ConstConfigRcPtr createBuiltinConfig() {
    auto config = OCIO::Config::Create();
    config->setName("probe-builtin");
    config->setDescription(
        "probe built-in config: scene-linear spaces from OpenColorIO BuiltinTransforms, reference "
        "ACES2065-1 (docs/color.md)");
    config->setMajorVersion(2);
    config->setMinorVersion(1);

    const auto fwd = OCIO::TRANSFORM_DIR_FORWARD;
    const auto inv = OCIO::TRANSFORM_DIR_INVERSE;

    auto aces = makeSpace("ACES2065-1", "ACES", "scene-linear",
                          "ACES2065-1: linear AP0 primaries, ACES white (the reference space)",
                          {"aces2065_1", "ACES - ACES2065-1", "lin_ap0"});
    config->addColorSpace(aces);

    auto acescg = makeSpace("ACEScg", "ACES", "scene-linear", "ACEScg: linear AP1 primaries, ACES white",
                            {"ACES - ACEScg", "lin_ap1"});
    acescg->setTransform(builtin("ACEScg_to_ACES2065-1", fwd), OCIO::COLORSPACE_DIR_TO_REFERENCE);
    config->addColorSpace(acescg);

    auto rec709 = makeSpace("lin_rec709", "Utility", "scene-linear",
                            "Linear Rec.709 (sRGB) primaries, D65 white; the default working space",
                            {"Linear Rec.709 (sRGB)", "lin_srgb", "lin_rec709_srgb"});
    {
        auto g = OCIO::GroupTransform::Create();
        g->appendTransform(builtin("UTILITY - ACES-AP1_to_LINEAR-REC709_BFD", inv));
        g->appendTransform(builtin("ACEScg_to_ACES2065-1", fwd));
        rec709->setTransform(g, OCIO::COLORSPACE_DIR_TO_REFERENCE);
    }
    config->addColorSpace(rec709);

    auto p3 =
        makeSpace("lin_p3d65", "Utility", "scene-linear", "Linear P3-D65 primaries, D65 white", {"Linear P3-D65"});
    {
        auto g = OCIO::GroupTransform::Create();
        g->appendTransform(matrixTransform(rgbToXyz(kP3D65Chromaticities)));
        g->appendTransform(builtin("UTILITY - ACES-AP0_to_CIE-XYZ-D65_BFD", inv));
        p3->setTransform(g, OCIO::COLORSPACE_DIR_TO_REFERENCE);
    }
    config->addColorSpace(p3);

    auto xyz = makeSpace(kXyzSpace, "Utility", "scene-linear", "CIE XYZ, D65 white (Bradford from ACES white)",
                         {"cie_xyz_d65"});
    xyz->setTransform(builtin("UTILITY - ACES-AP0_to_CIE-XYZ-D65_BFD", inv), OCIO::COLORSPACE_DIR_TO_REFERENCE);
    config->addColorSpace(xyz);

    auto srgb = makeSpace("srgb_texture", "Utility", "sdr-video",
                          "sRGB-encoded texture (IEC 61966-2-1 piecewise curve), Rec.709 primaries, D65",
                          {"sRGB - Texture", "srgb_tx", "srgb"});
    {
        auto curve = OCIO::ExponentWithLinearTransform::Create();
        const double gamma[4] = {2.4, 2.4, 2.4, 1.0};
        const double offset[4] = {0.055, 0.055, 0.055, 0.0};
        curve->setGamma(gamma);
        curve->setOffset(offset);
        curve->setDirection(fwd);  // forward: encoded -> linear
        auto g = OCIO::GroupTransform::Create();
        g->appendTransform(curve);
        g->appendTransform(builtin("UTILITY - ACES-AP1_to_LINEAR-REC709_BFD", inv));
        g->appendTransform(builtin("ACEScg_to_ACES2065-1", fwd));
        srgb->setTransform(g, OCIO::COLORSPACE_DIR_TO_REFERENCE);
    }
    config->addColorSpace(srgb);

    auto cct = makeSpace("ACEScct", "ACES", "log", "ACEScct: AP1 primaries, ACEScct log encoding (S-2016-001)",
                         {"ACES - ACEScct"});
    cct->setTransform(builtin("ACEScct_to_ACES2065-1", fwd), OCIO::COLORSPACE_DIR_TO_REFERENCE);
    config->addColorSpace(cct);

    auto raw = makeSpace("raw", "Utility", "data", "Data: never colour-converted", {"Raw", "Utility - Raw"});
    raw->setIsData(true);
    config->addColorSpace(raw);

    // Roles (OCIO v2 names).
    config->setRole(OCIO::ROLE_DEFAULT, "raw");
    config->setRole(OCIO::ROLE_DATA, "raw");
    config->setRole(OCIO::ROLE_REFERENCE, "ACES2065-1");
    config->setRole(OCIO::ROLE_INTERCHANGE_SCENE, "ACES2065-1");
    config->setRole(OCIO::ROLE_SCENE_LINEAR, "lin_rec709");
    config->setRole(OCIO::ROLE_RENDERING, "lin_rec709");
    config->setRole(OCIO::ROLE_COMPOSITING_LOG, "ACEScct");
    config->setRole(OCIO::ROLE_COLOR_TIMING, "ACEScct");
    config->setRole(OCIO::ROLE_INTERCHANGE_DISPLAY, kXyzSpace);
    config->setRole(OCIO::ROLE_COLOR_PICKING, "srgb_texture");
    config->setRole(OCIO::ROLE_TEXTURE_PAINT, "srgb_texture");
    config->setRole(OCIO::ROLE_MATTE_PAINT, "srgb_texture");

    // A minimal display so that viewers (and ociocheck) have one.
    config->addDisplayView("sRGB", "Un-tone-mapped", "srgb_texture", "");
    config->addDisplayView("sRGB", "Raw", "raw", "");
    config->setActiveDisplays("sRGB");
    config->setActiveViews("Un-tone-mapped, Raw");

    config->validate();
    return config;
}

// --- config and processor caches ---------------------------------------------------------

struct ConfigEntry {
    OCIO::ConstConfigRcPtr config;
    std::string source;  // "" for the built-in config, else the $OCIO path
    std::optional<Error> error;
    std::map<std::pair<std::string, std::string>, OCIO::ConstCPUProcessorRcPtr> processors;
};

std::mutex g_mutex;                            // guards the two maps below
std::map<std::string, ConfigEntry> g_configs;  // keyed by the value of $OCIO ("" = unset)

const OCIO::ConstConfigRcPtr& builtinConfigLocked() {
    ConfigEntry& e = g_configs[""];
    if (!e.config && !e.error) {
        try {
            e.config = createBuiltinConfig();
        } catch (const OCIO::Exception& ex) {
            e.error = makeError(ErrorCode::InputInvalid, std::string("built-in OpenColorIO config: ") + ex.what());
        }
    }
    return e.config;
}

// The active config entry: $OCIO when set and non-empty, else the built-in one. Caller holds g_mutex.
ConfigEntry& activeEntryLocked() {
    const char* env = std::getenv("OCIO");
    const std::string source = env ? env : "";
    if (source.empty()) {
        builtinConfigLocked();
        return g_configs[""];
    }
    ConfigEntry& e = g_configs[source];
    if (!e.config && !e.error) {
        e.source = source;
        try {
            e.config = OCIO::Config::CreateFromFile(source.c_str());
        } catch (const OCIO::Exception& ex) {
            e.error = makeError(ErrorCode::InputInvalid,
                                std::string("the OpenColorIO config named by $OCIO cannot be used: ") + ex.what() +
                                    " (fix it or unset OCIO to use the built-in config)",
                                source);
        }
    }
    return e;
}

std::string knownNames(const OCIO::ConstConfigRcPtr& config) {
    std::string out;
    for (int i = 0; i < config->getNumColorSpaces(); ++i) {
        if (!out.empty()) out += ", ";
        out += config->getColorSpaceNameByIndex(i);
    }
    return out;
}

Status checkName(const ConfigEntry& e, const std::string& name) {
    if (e.config->getColorSpace(name.c_str())) return {};
    return makeError(ErrorCode::InvalidArgument,
                     "unknown colour space '" + name + "' (known in the " +
                         (e.source.empty() ? std::string("built-in config") : "config $OCIO=" + e.source) + ": " +
                         knownNames(e.config) + ")");
}

class OcioConverter final : public ColorConverter {
public:
    explicit OcioConverter(OCIO::ConstCPUProcessorRcPtr cpu) : m_cpu(std::move(cpu)) {}
    void apply(float* rgb, long long count) const override {
        if (m_cpu->isNoOp()) return;
        for (long long start = 0; start < count; start += kApplyChunk) {
            const long n = static_cast<long>(std::min(kApplyChunk, count - start));
            OCIO::PackedImageDesc desc(rgb + start * 3, n, 1, 3);
            m_cpu->apply(desc);
        }
    }
    bool isIdentity() const override { return m_cpu->isNoOp() || m_cpu->isIdentity(); }

private:
    OCIO::ConstCPUProcessorRcPtr m_cpu;
};

// CPU processor for a transform in the given config. Lossless optimisation only: the default
// (VERY_GOOD) uses fast approximations of pow() that break 1e-6 round trips.
OCIO::ConstCPUProcessorRcPtr cpuProcessor(const OCIO::ConstProcessorRcPtr& p) {
    return p->getOptimizedCPUProcessor(OCIO::BIT_DEPTH_F32, OCIO::BIT_DEPTH_F32, OCIO::OPTIMIZATION_LOSSLESS);
}

std::vector<std::string> builtinColorSpacesImpl() {
    std::lock_guard<std::mutex> lock(g_mutex);
    std::vector<std::string> names;
    const auto& config = builtinConfigLocked();
    if (!config) return names;
    for (int i = 0; i < config->getNumColorSpaces(); ++i) names.emplace_back(config->getColorSpaceNameByIndex(i));
    return names;
}

std::string builtinConfigTextImpl() {
    std::lock_guard<std::mutex> lock(g_mutex);
    const auto& config = builtinConfigLocked();
    if (!config) return {};
    std::ostringstream os;
    config->serialize(os);
    return os.str();
}

Result<std::unique_ptr<ColorConverter>> makeColorConverterImpl(const std::string& from, const std::string& to) {
    std::lock_guard<std::mutex> lock(g_mutex);
    ConfigEntry& e = activeEntryLocked();
    if (e.error) return *e.error;
    for (const std::string* name : {&from, &to}) {
        if (Status s = checkName(e, *name); !s) return s.error();
    }
    const auto key = std::make_pair(from, to);
    auto it = e.processors.find(key);
    if (it == e.processors.end()) {
        try {
            it = e.processors.emplace(key, cpuProcessor(e.config->getProcessor(from.c_str(), to.c_str()))).first;
        } catch (const OCIO::Exception& ex) {
            return makeError(ErrorCode::InvalidArgument,
                             "cannot convert colour space '" + from + "' to '" + to + "': " + ex.what(), e.source);
        }
    }
    return std::unique_ptr<ColorConverter>(std::make_unique<OcioConverter>(it->second));
}

// Other primaries: the matrix (file RGB -> linear Rec.709, computed by color.cpp), then the
// config's lin_rec709 -> `to`. Going through lin_rec709 (not an XYZ space, which OCIO 2.1
// configs often define only as a display-referred space) needs only that one name.
Result<std::unique_ptr<ColorConverter>> makeMatrixConverterImpl(const glm::dmat3& m, const std::string& to) {
    std::lock_guard<std::mutex> lock(g_mutex);
    ConfigEntry& e = activeEntryLocked();
    if (e.error) return *e.error;
    if (Status s = checkName(e, "lin_rec709"); !s) return s.error();
    if (Status s = checkName(e, to); !s) return s.error();
    try {
        auto group = OCIO::GroupTransform::Create();
        group->appendTransform(matrixTransform(m));
        auto cst = OCIO::ColorSpaceTransform::Create();
        cst->setSrc("lin_rec709");
        cst->setDst(to.c_str());
        group->appendTransform(cst);
        return std::unique_ptr<ColorConverter>(
            std::make_unique<OcioConverter>(cpuProcessor(e.config->getProcessor(group))));
    } catch (const OCIO::Exception& ex) {
        return makeError(ErrorCode::InvalidArgument, std::string("cannot convert EXR chromaticities: ") + ex.what(),
                         e.source);
    }
}

constexpr OcioApi kApi{PROBE_OCIO_ABI_VERSION, kPluginBuildId,         builtinColorSpacesImpl,
                       builtinConfigTextImpl,  makeColorConverterImpl, makeMatrixConverterImpl};

}  // namespace
}  // namespace probe::detail

extern "C" {

__attribute__((visibility("default"))) int probe_ocio_abi_version(void) { return PROBE_OCIO_ABI_VERSION; }

__attribute__((visibility("default"))) const probe::detail::OcioApi* probe_ocio_api(void) {
    return &probe::detail::kApi;
}
}
