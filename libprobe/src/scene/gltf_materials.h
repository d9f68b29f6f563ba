// SPDX-License-Identifier: Apache-2.0
// glTF materials and their base-colour textures -> SceneMaterial, AlphaTexture, ColorTexture
// (docs/shadowbake.md#scene). Images are decoded only when a material uses them, once each,
// after their dimensions are checked against the load's pixel budget.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <probe/gltf_scene.h>

#include "scene/gltf_accessor.h"

namespace probe::gltf {

/// The encoded bytes of every image that tinygltf read from a URI (images in buffer views are
/// read from their view when decoded). Filled by keepImageBytes() during tinygltf's load.
struct EncodedImages {
    std::map<int, std::vector<unsigned char>> uri_bytes;
};

/// tinygltf image callback: keeps the encoded bytes instead of decoding (user = EncodedImages).
bool keepImageBytes(tinygltf::Image* image, int image_idx, std::string* err, std::string* warn, int req_width,
                    int req_height, const unsigned char* bytes, int size, void* user);

/// Fills scene.materials (index 0 = the default material, glTF material k = k + 1),
/// scene.textures (alpha of MASK materials' base-colour textures) and, when
/// options.color_textures, scene.color_textures.
Status collectMaterials(const tinygltf::Model& model, const nlohmann::json& doc, const EncodedImages& images,
                        const AccessorReader& reader, const GltfLoadOptions& options, Scene& scene);

}  // namespace probe::gltf
