// SPDX-License-Identifier: Apache-2.0
// Engine image-based-lighting files: RGBD as Babylon.js encodes it, the glTF
// EXT_lights_image_based light and its merge into a scene, and Babylon.js .env files
// (docs/specular.md#rgbd, #gltf-ext_lights_image_based, #babylon-env). PNGs are written by
// OpenImageIO (encodePng, image_io.h).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <probe/error.h>

namespace probe {

/// RGBD range: values up to this survive the encoding; brighter channels saturate.
constexpr double kRgbdMaxRange = 255.0;

/// Babylon.js `toRGBD` (Shaders/ShadersInclude/helperFunctions) as its RGBD textures store it in
/// 8 bits: m = max(r, g, b, 1e-7), D = min(floor(max(255/m, 1)), 255) / 255, RGB = round(255 *
/// clamp((c D)^(1/2.2), 0, 1)), A = 255 D. `texels` RGB floats in, RGBA bytes out.
void rgbdEncode(const float* rgb, size_t texels, uint8_t* rgba);

/// Babylon.js `fromRGBD`: c = (RGB/255)^2.2 / (A/255).
void rgbdDecode(const uint8_t* rgba, size_t texels, float* rgb);

/// One size x size face of RGB floats (row 0 on top) as a 4-channel 8-bit RGBD PNG; `mirror`
/// reverses every row (EXT_lights_image_based stores faces flipped about the vertical axis).
/// Errors: as encodePng.
Result<std::vector<uint8_t>> rgbdFacePng(int size, const float* rgb, bool mirror);

/// The EXT_lights_image_based light: `profile_data` is shproject's `gltf` profile data
/// (intensity, rotation, irradianceCoefficients, sh_profiles.h); adds specularImageSize = size
/// and specularImages[k][f] = first_image + 6k + f for `levels` levels.
nlohmann::ordered_json gltfImageBasedLight(const nlohmann::ordered_json& profile_data, int size, int levels,
                                           int first_image);

/// Merges `light` into a glTF document: appends `image_uris` (PNG) to `images` and the light to
/// `extensions.EXT_lights_image_based.lights` (its specularImages shifted by the images already
/// there), adds the extension to `extensionsUsed`, and points the default scene (`scene`, or
/// scene 0) at it. A document without scenes gets one. Errors: InputInvalid (not a glTF 2.0
/// JSON object, malformed arrays, a scene index out of range).
Result<nlohmann::ordered_json> injectGltfLight(nlohmann::ordered_json doc, nlohmann::ordered_json light,
                                               const std::vector<std::string>& image_uris);

/// Babylon.js `SphericalPolynomial.updateFromHarmonics`: the polynomial (x, y, z, xx, yy, zz,
/// yz, zx, xy) of nine Condon-Shortley harmonics (l00, l1-1, l10, l11, l2-2, l2-1, l20, l21, l22).
std::array<glm::dvec3, 9> babylonPolynomialFromHarmonics(const std::array<glm::dvec3, 9>& h);

/// A Babylon.js .env file (EnvironmentTextureTools, version 2): the magic bytes, the JSON header
/// (width, imageType image/png, irradiance polynomial, specular mipmaps with positions and
/// lengths, lodGenerationScale) NUL-terminated, then the PNGs level by level, six faces each.
/// `pngs` holds log2(width) + 1 levels of six. Errors: InvalidArgument (wrong image count).
Result<std::vector<uint8_t>> encodeBabylonEnv(int width, const std::vector<std::vector<uint8_t>>& pngs,
                                              const std::array<glm::dvec3, 9>& polynomial, double lod_generation_scale);

}  // namespace probe
