// SPDX-License-Identifier: Apache-2.0
// The scene the shadow and rendering passes work on: world-space triangles with their
// materials, alpha-mask and base-colour textures, lights and cameras. Plain data, independent
// of the file format it came from (glTF 2.0 through gltf_scene.h; docs/shadowbake.md#scene).
//
// Conventions:
//   - Frame: right-handed, +Y up, metres.
//   - Triangles are stored with the winding a viewer uses for facing: "front" is always
//     counter-clockwise in NDC (mirrored transforms are already accounted for).
//   - Texture rows: row 0 is the image's top row, addressed with v = 0; texel centres at
//     ((i + 0.5) / width, (j + 0.5) / height).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace probe {

/// How a material's alpha is used.
enum class AlphaMode { Opaque, Mask, Blend };

/// The kind of a punctual light.
enum class LightKind { Directional, Point, Spot };

/// "directional", "point" or "spot" (the spelling of KHR_lights_punctual and the sidecar).
const char* lightKindName(LightKind kind);
/// The inverse of lightKindName(); nullopt for any other string.
std::optional<LightKind> parseLightKind(std::string_view name);

/// Texture-coordinate wrapping outside [0, 1].
enum class WrapMode { Repeat, ClampToEdge, MirroredRepeat };

/// A texture filter; mipmapped filters occur only as minification filters.
enum class TextureFilter {
    Unspecified,  ///< the file gives none (the renderer chooses)
    Nearest,
    Linear,
    NearestMipmapNearest,
    LinearMipmapNearest,
    NearestMipmapLinear,
    LinearMipmapLinear,
};

/// A texture reduced to its alpha channel. Sampling: wrap modes, NEAREST or LINEAR
/// magnification (no mipmaps: a shadow map asks "is this point covered", not a filtered mean).
struct AlphaTexture {
    int width = 0;
    int height = 0;
    std::vector<float> alpha;  ///< width*height values in [0, 1]
    WrapMode wrap_s = WrapMode::Repeat;
    WrapMode wrap_t = WrapMode::Repeat;
    TextureFilter mag_filter = TextureFilter::Unspecified;  ///< Nearest samples the nearest texel, else bilinear
};

/// A decoded base-colour image for renderers: RGBA8 (16-bit images reduced to their high byte,
/// 1..3-channel images expanded: grey → RGB, missing alpha = 255), values as stored in the
/// file (sRGB-encoded; decoding to linear is the renderer's job). Sampler defaults when the
/// texture has none: Repeat, filters Unspecified.
struct ColorTexture {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;  ///< width*height*4 bytes
    WrapMode wrap_s = WrapMode::Repeat;
    WrapMode wrap_t = WrapMode::Repeat;
    TextureFilter mag_filter = TextureFilter::Unspecified;
    TextureFilter min_filter = TextureFilter::Unspecified;
};

/// What the depth passes and renderers need from a material.
struct SceneMaterial {
    AlphaMode alpha_mode = AlphaMode::Opaque;
    double alpha_cutoff = 0.5;
    double base_alpha = 1.0;  ///< base colour factor alpha
    int texture = -1;         ///< MASK materials only: index into Scene::textures (base colour alpha), or -1
    bool double_sided = false;
    glm::dvec4 base_color{1.0};  ///< base colour factor (linear RGBA)
    double metallic = 1.0;       ///< metallicFactor (glTF default 1)
    double roughness = 1.0;      ///< roughnessFactor, perceptual (glTF default 1)
    /// Every material with a decodable base-colour texture: index into Scene::color_textures,
    /// else -1.
    int color_texture = -1;
    int tex_coord = 0;  ///< the texture-coordinate set of the base-colour texture (SceneTriangle::uv)
};

/// One world-space triangle. `material` indexes Scene::materials; `uv` indexes Scene::uvs
/// (the base-colour texture coordinates of the three corners, for every material with a
/// base-colour texture whose primitive has that coordinate set) or is -1; `n` indexes
/// Scene::normals or is -1 when the source has no vertex normals. Corner order is the stored
/// winding (p, uv and n are permuted together where the transform mirrors).
struct SceneTriangle {
    glm::dvec3 p[3];
    std::uint32_t material = 0;
    std::int32_t uv = -1;
    std::int32_t n = -1;
};

/// A punctual light instanced by a node (or given on the command line, node = -1).
struct SceneLight {
    std::string name;      ///< the light's name ("" when it has none)
    int light_index = -1;  ///< index in the file's light list, -1 for command-line lights
    int node = -1;
    LightKind type = LightKind::Directional;
    glm::dvec3 color{1.0};
    double intensity = 1.0;
    double range = 0.0;       ///< 0 = infinite
    double inner_cone = 0.0;  ///< radians
    double outer_cone = 0.7853981633974483;
    glm::dmat4 world{1.0};  ///< the node's world matrix (the light looks down its −Z)
};

/// A camera instanced by a node.
struct SceneCamera {
    std::string name;
    int camera_index = -1;
    int node = -1;
    bool perspective = true;
    double yfov = 0.8;    ///< radians
    double aspect = 0.0;  ///< 0 when the file gives none
    double znear = 0.1;
    double zfar = 0.0;              ///< 0 when the file gives none (infinite projection)
    double xmag = 1.0, ymag = 1.0;  ///< orthographic half sizes
    glm::dmat4 world{1.0};
};

/// A loaded scene.
struct Scene {
    std::string path;
    std::vector<SceneTriangle> triangles;
    std::vector<std::array<glm::dvec2, 3>> uvs;
    /// Per-corner unit normals in world space: the vertex normal transformed by the inverse
    /// transpose of the vertex's world matrix and normalised. With the winding reversal of
    /// mirrored transforms the normals stay on the counter-clockwise front side. A zero or
    /// non-finite normal is replaced by the triangle's face normal.
    std::vector<std::array<glm::dvec3, 3>> normals;
    std::vector<SceneMaterial> materials;      ///< index 0 is the default material
    std::vector<AlphaTexture> textures;        ///< MASK alpha textures (for coverage)
    std::vector<ColorTexture> color_textures;  ///< base-colour images (for renderers)
    std::vector<SceneLight> lights;
    std::vector<SceneCamera> cameras;
    glm::dvec3 bounds_min{0.0}, bounds_max{0.0};  ///< over every triangle corner
    std::vector<std::string> files_read;          ///< the scene file and every file it referenced
    std::vector<std::string> notes;               ///< things skipped (POINTS/LINES primitives, ...)
};

/// Whether triangle `tri` covers the point with barycentric coordinates (b0, b1, b2)
/// (b0 for p[0]): false only for alphaMode MASK where base_alpha × texture alpha at the
/// interpolated texture coordinate is below alpha_cutoff. Thread-safe.
bool alphaCovers(const Scene& scene, std::size_t tri, double b0, double b1, double b2);

/// The texture's alpha at (u, v) with the texture's wrap and filter modes.
double sampleAlpha(const AlphaTexture& texture, double u, double v);

}  // namespace probe
