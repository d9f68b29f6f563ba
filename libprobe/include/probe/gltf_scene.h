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

#include <string>

#include <probe/error.h>
#include <probe/scene.h>

namespace probe {

/// How the glTF is turned into triangles.
struct GltfLoadOptions {
    int scene = -1;           ///< -1 = the file's default scene (else scene 0)
    bool skip_blend = false;  ///< drop alphaMode BLEND triangles
    /// Decode base-colour images into Scene::color_textures (renderers); the alpha of MASK
    /// materials is decoded either way.
    bool color_textures = true;
    /// Pixels all decoded textures may have together; an image is checked against it from its
    /// header before it is decoded.
    long long max_texture_pixels = 1LL << 28;
    /// When not empty, every file the document references (buffers, images) must lie in this
    /// directory tree (after resolving `..` and symbolic links); the document itself may lie
    /// anywhere.
    std::string confine_to;
};

/// Loads a .gltf (external or data-URI buffers) or .glb file (docs/shadowbake.md#scene).
/// Every accessor, buffer view, index and node reference is bound-checked; every property of
/// the glTF 2.0 core schema and of KHR_lights_punctual is type-checked.
/// Errors: InputUnreadable (missing file or buffer, not glTF, truncated, an alpha-mask image
/// that cannot be decoded), InputInvalid (wrong JSON types or values, JSON nested too deeply,
/// references or indices out of range, the default scene missing, node cycles, NaN/Inf
/// vertices, a scene without triangles, textures over the pixel budget, a referenced file
/// outside `confine_to`), Unsupported (required KHR_draco_mesh_compression /
/// EXT_meshopt_compression or EXT_mesh_gpu_instancing; the message names it), InvalidArgument
/// (`options.scene` does not exist). Unknown required extensions and skipped primitives are
/// reported in Scene::notes.
Result<Scene> loadGltfScene(const std::string& path, const GltfLoadOptions& options = {});

}  // namespace probe
