// SPDX-License-Identifier: Apache-2.0
// specular's engine IBL outputs: glTF EXT_lights_image_based (a folder, or merged into a scene)
// and Babylon.js .env (docs/specular.md#gltf-ext_lights_image_based, #babylon-env).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <probe/sh.h>
#include <probe/specular.h>

namespace probe::specular {

/// The GGX alpha of each level of a Babylon.js cube of face size `size`: 0 for level 0, then
/// 2^(k / 0.8) / size (Babylon's HDRFiltering with lodGenerationScale 0.8), log2(size) + 1 levels.
std::vector<double> babylonLevelAlphas(int size);
constexpr double kBabylonLodGenerationScale = 0.8;

/// `-o DIR/`: DIR/specular_<l>_<face>.png and DIR/ibl.gltf. With a non-empty `inject` scene:
/// `out` is the merged scene and the PNGs are <out stem>_specular_<l>_<face>.png beside it.
/// `radiance` is the SH of the same map in the world frame. All files or none.
/// Returns the summary's per-level entries. Errors: InputUnreadable/InputInvalid (the scene),
/// OutputFailed, NotBuilt (no PNG writer).
Result<nlohmann::ordered_json> writeGltfLight(const std::vector<CubeLevel>& chain, const ShCoeffs& radiance,
                                              const std::string& out, const std::string& inject,
                                              const std::vector<std::string>& inputs, const std::string& generator);

/// `-o NAME.env`: one Babylon .env (levels of babylonLevelAlphas, irradiance polynomial from
/// `radiance`). Errors: InvalidArgument (not a full chain), OutputFailed, NotBuilt.
Result<nlohmann::ordered_json> writeBabylonEnv(const std::vector<CubeLevel>& chain, const ShCoeffs& radiance,
                                               const std::string& out, const std::vector<std::string>& inputs);

}  // namespace probe::specular
