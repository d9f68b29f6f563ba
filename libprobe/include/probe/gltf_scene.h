// SPDX-License-Identifier: Apache-2.0
// glTF 2.0 scenes (through tinygltf) flattened to a world-space triangle soup, plus the
// scene's KHR_lights_punctual lights and cameras with their world transforms.
//
// Geometry is the static pose a conforming viewer shows with no animation (docs/shadowbake.md):
//   - the whole node hierarchy of the chosen scene (TRS or matrix);
//   - morph weights from node.weights, else mesh.weights, else 0 (POSITION targets only);
//   - skinned meshes: Σ_k w_k · jointWorld[j_k] · inverseBindMatrix[j_k] · p, ignoring the
//     skinned node's own transform (glTF 2.0 §3.7.3);
//   - TRIANGLES / TRIANGLE_STRIP / TRIANGLE_FAN, indexed or not; POINTS / LINES skipped (noted);
//   - triangles are stored with the winding a viewer uses for facing: reversed where the
//     world matrix (for skins: the blended matrix of the triangle's first vertex) has det < 0,
//     so "front" is always counter-clockwise in NDC.
// Frame: glTF's (right-handed, +Y up, metres).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <probe/error.h>

namespace probe {

/// Alpha mode of a glTF material.
enum class AlphaMode { Opaque, Mask, Blend };

/// An RGBA8/16 texture reduced to its alpha channel (row 0 = the image's top row, which glTF
/// addresses with v = 0). Sampling follows the glTF sampler: wrap modes, NEAREST or LINEAR
/// magnification (no mipmaps: a shadow map asks "is this point covered", not a filtered mean).
struct AlphaTexture {
    int width = 0;
    int height = 0;
    std::vector<float> alpha;  ///< width*height values in [0, 1]
    int wrap_s = 10497;        ///< GL enum: 10497 REPEAT, 33071 CLAMP_TO_EDGE, 33648 MIRRORED_REPEAT
    int wrap_t = 10497;
    bool nearest = false;  ///< magFilter NEAREST (9728)
};

/// A decoded base-colour image for renderers: RGBA8 as tinygltf decodes it (16-bit images
/// reduced to their high byte, 1..3-channel images expanded: grey → RGB, missing alpha = 255),
/// values as stored in the file (glTF base colour textures are sRGB-encoded; decoding to
/// linear is the renderer's job). Row 0 = the image's top row (glTF v = 0). Sampler fields are
/// the glTF sampler's GL enums (defaults when the texture has no sampler: REPEAT, filters -1 =
/// unspecified).
struct ColorTexture {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;  ///< width*height*4 bytes
    int wrap_s = 10497;              ///< 10497 REPEAT, 33071 CLAMP_TO_EDGE, 33648 MIRRORED_REPEAT
    int wrap_t = 10497;
    int mag_filter = -1;  ///< 9728 NEAREST, 9729 LINEAR, -1 unspecified
    int min_filter = -1;  ///< 9728..9987 (NEAREST..LINEAR_MIPMAP_LINEAR), -1 unspecified
};

/// What the depth passes and renderers need from a glTF material.
struct SceneMaterial {
    AlphaMode alpha_mode = AlphaMode::Opaque;
    double alpha_cutoff = 0.5;
    double base_alpha = 1.0;  ///< baseColorFactor.a
    int texture = -1;         ///< MASK materials only: index into Scene::textures (baseColorTexture's alpha), or -1
    bool double_sided = false;
    glm::dvec4 base_color{1.0};  ///< baseColorFactor (linear RGBA)
    /// Every material with a decodable baseColorTexture: index into Scene::color_textures, else
    /// -1 (also -1 when tinygltf left the image undecoded).
    int color_texture = -1;
    int tex_coord = 0;  ///< baseColorTexture.texCoord (the TEXCOORD_n set of SceneTriangle::uv)
};

/// One world-space triangle. `material` indexes Scene::materials; `uv` indexes Scene::uvs
/// (the baseColorTexture coordinates — set baseColorTexture.texCoord — of the three corners,
/// for every material with a baseColorTexture whose primitive has that TEXCOORD set) or is -1;
/// `n` indexes Scene::normals (the glTF NORMAL attribute of the three corners, world space)
/// or is -1 when the primitive has no NORMAL. Corner order is the stored winding (p, uv and n
/// are permuted together where det < 0).
struct SceneTriangle {
    glm::dvec3 p[3];
    std::uint32_t material = 0;
    std::int32_t uv = -1;
    std::int32_t n = -1;
};

/// A KHR_lights_punctual light instanced by a node (or given on the command line, node = -1).
struct SceneLight {
    std::string name;      ///< the light's name ("" when it has none)
    int light_index = -1;  ///< index in KHR_lights_punctual.lights, -1 for command-line lights
    int node = -1;
    std::string type;  ///< "directional", "spot" or "point"
    glm::dvec3 color{1.0};
    double intensity = 1.0;
    double range = 0.0;       ///< 0 = infinite
    double inner_cone = 0.0;  ///< radians
    double outer_cone = 0.7853981633974483;
    glm::dmat4 world{1.0};  ///< the node's world matrix (the light looks down its −Z)
};

/// A glTF camera instanced by a node.
struct SceneCamera {
    std::string name;
    int camera_index = -1;
    int node = -1;
    bool perspective = true;
    double yfov = 0.8;    ///< radians
    double aspect = 0.0;  ///< 0 when the glTF gives none
    double znear = 0.1;
    double zfar = 0.0;              ///< 0 when the glTF gives none (infinite projection)
    double xmag = 1.0, ymag = 1.0;  ///< orthographic half sizes
    glm::dmat4 world{1.0};
};

/// A loaded scene.
struct Scene {
    std::string path;
    std::vector<SceneTriangle> triangles;
    std::vector<std::array<glm::dvec2, 3>> uvs;
    /// Per-corner unit normals: the NORMAL attribute (morphed like POSITION when targets carry
    /// NORMAL) transformed by the inverse transpose of the vertex's world matrix (node or
    /// blended skin matrix) and normalised. That matrix keeps the surface orientation of the
    /// mirrored geometry, so with the winding reversal for det < 0 the normals stay on the
    /// counter-clockwise front side exactly like the reversed face normal. A zero or non-finite
    /// normal is replaced by the triangle's face normal.
    std::vector<std::array<glm::dvec3, 3>> normals;
    std::vector<SceneMaterial> materials;      ///< index 0 is the glTF default material
    std::vector<AlphaTexture> textures;        ///< MASK alpha textures (for coverage)
    std::vector<ColorTexture> color_textures;  ///< base-colour images (for renderers)
    std::vector<SceneLight> lights;
    std::vector<SceneCamera> cameras;
    glm::dvec3 bounds_min{0.0}, bounds_max{0.0};  ///< over every triangle corner
    std::vector<std::string> files_read;          ///< the scene file and every buffer/image read
    std::vector<std::string> notes;               ///< things skipped (POINTS/LINES primitives, ...)
};

/// How the glTF is turned into triangles.
struct GltfLoadOptions {
    int scene = -1;           ///< -1 = the file's default scene (else scene 0)
    bool skip_blend = false;  ///< drop alphaMode BLEND triangles (`--blend skip`)
};

/// Loads a .gltf (external or data-URI buffers) or .glb file.
/// Every accessor, buffer view, index and node reference is bound-checked; the JSON is
/// type-checked for every property used.
/// Errors: InputUnreadable (missing file or buffer, not glTF, truncated), InputInvalid (wrong
/// JSON types, references or indices out of range, node cycles, NaN/Inf vertices, a scene
/// without triangles), Unsupported (required KHR_draco_mesh_compression / EXT_meshopt_compression
/// or EXT_mesh_gpu_instancing; the message names it), InvalidArgument (`options.scene` does not
/// exist). Unknown required extensions and skipped primitives are reported in Scene::notes.
Result<Scene> loadGltfScene(const std::string& path, const GltfLoadOptions& options = {});

/// Whether triangle `tri` covers the point with barycentric coordinates (b0, b1, b2)
/// (b0 for p[0]): false only for alphaMode MASK where baseColorFactor.a × texture alpha at the
/// interpolated texture coordinate is below alphaCutoff. Thread-safe.
bool alphaCovers(const Scene& scene, std::size_t tri, double b0, double b1, double b2);

/// The texture's alpha at (u, v) with the texture's wrap and filter modes.
double sampleAlpha(const AlphaTexture& texture, double u, double v);

}  // namespace probe
