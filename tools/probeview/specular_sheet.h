// SPDX-License-Identifier: Apache-2.0
// `probeview --specular CUBE.ktx2 --lut LUT.exr [--sh SH.json]`: metallic-roughness spheres lit by
// split-sum image-based lighting through shaders/ibl_specular.glsl (docs/probeview.md#split-sum-shading).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <probe/error.h>
#include <probe/image_io.h>
#include <probe/ktx2.h>

#include "gl_util.h"
#include "image_out.h"
#include "sh_lighting.h"

namespace probe::view {

/// The prefiltered radiance cube (every level, RGB32F, LINEAR_MIPMAP_LINEAR / LINEAR, CLAMP_TO_EDGE,
/// seamless filtering off: bilinear within a face) and the BRDF table (RGB32F, LINEAR,
/// CLAMP_TO_EDGE, rows in file order) as GL textures. Needs a current context. Moves only.
class IblTextures {
public:
    /// Errors: InputInvalid (no level, or an empty table), with the file's path set by the caller.
    static Result<IblTextures> create(const std::vector<KtxCubeLevel>& levels, const Image& lut);
    IblTextures(IblTextures&& o) noexcept;
    IblTextures& operator=(IblTextures&&) = delete;
    IblTextures(const IblTextures&) = delete;
    ~IblTextures();
    int levels() const { return m_levels; }
    void bind(int cube_unit, int lut_unit) const;

private:
    IblTextures() = default;
    GLuint m_cube = 0, m_lut = 0;
    int m_levels = 0;
};

/// The cube's level roughness: its `probe:roughness` key (docs/specular.md#ktx2), when present, must
/// be r_k = k / (N - 1) for its N levels (within 1e-6), the chain the shader assumes (a
/// `--level-roughness babylon` chain is not). Errors: InputInvalid naming the mismatch, path set.
Status checkLevelRoughness(const KtxCube& cube, const std::string& path);

/// The inputs of --specular and --lut (docs/probeview.md#split-sum-shading), read before any GL
/// context exists.
struct IblFiles {
    KtxCube cube;
    Image lut;
};

/// Reads the cube (readKtx2CubeFile, then checkLevelRoughness) and the BRDF table (libprobe's image
/// reader; refused when its `probe:lut` attribute names another kind than ggx). Errors: those of
/// the readers, InputInvalid for the checks, with the file's path set.
Result<IblFiles> loadIblFiles(const std::string& cube_path, const std::string& lut_path);

/// A glTF metallic-roughness material without textures.
struct IblMaterial {
    glm::vec3 base_color{1.0f};
    float metallic = 0.0f;
    float roughness = 0.0f;  ///< perceptual roughness
};

/// One sphere, size x size pixels, row 0 on top, seen orthographically from +Z (view direction
/// v = +Z at every pixel). Covered pixels have alpha 1, the background 0.
struct IblSphereImages {
    int size = 0;
    std::vector<float> normal;    ///< (n, 1)
    std::vector<float> radiance;  ///< (L, 1): specular IBL + (with SH) the diffuse term
};

/// Renders one sphere of material `m`, with the SH diffuse term when `sh` is not null.
/// Errors: InvalidArgument (shader or framebuffer failure).
Result<IblSphereImages> renderIblSphere(const IblTextures& ibl, const ShLighting* sh, const IblMaterial& m, int size);

struct SpecularSheetOptions {
    int panel = 256;           ///< sphere size in pixels
    int columns = 6;           ///< roughness 0, 1/(columns-1), ..., 1
    std::optional<double> ev;  ///< unset: mean luminance of the spheres -> 0.18
    glm::vec3 base_color{0.95f, 0.90f, 0.80f};
};

/// The sheet: `columns` roughness values 0..1 across, metallic 0 (top row) and 1 (bottom row).
/// `ev_used` receives the exposure. Errors: those of renderIblSphere.
Result<RgbImage> renderSpecularSheet(const IblTextures& ibl, const ShLighting* sh, const SpecularSheetOptions& opt,
                                     double& ev_used);

}  // namespace probe::view
