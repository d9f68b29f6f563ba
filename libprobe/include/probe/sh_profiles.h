// SPDX-License-Identifier: Apache-2.0
// Engine profiles of SH lighting (`shproject --format`, docs/profiles.md): pure transforms of the glTF-frame
// radiance coefficients L_i (bands 0..2, index i = l(l+1)+m, the basis of sh.h) into what each
// engine reads. A profile changes only the frame and the scaling of the coefficients; it never
// implies a lat-long convention (that is chosen when projecting).
//
// Notation (docs/profiles.md): A_l = pi, 2pi/3, pi/4 (irradianceFactor); K_i the positive basis constants
// 1/(2 sqrt pi), sqrt(3/4pi) x3, sqrt(15/4pi) x2, sqrt(5/16pi), sqrt(15/4pi), sqrt(15/16pi);
// s_i the Condon-Shortley signs (-1 on i = 1, 3, 5, 7); m_x,i the signs of an x mirror (-1 on
// i = 3, 4, 7); m_z,i those of a z mirror (-1 on i = 2, 5, 7).
//
//   profile   stores f_i L_i with f_i =         consumer (docs/profiles.md has the exact decode)
//   json      1 (bare radiance, see below)      this project
//   threejs   1                                 three.js SphericalHarmonics3.fromArray
//   gltf      A_l s_i                           EXT_lights_image_based irradianceCoefficients
//   babylon   (A_l / pi) s_i m_x,i              Babylon.js SphericalHarmonics.FromArray, left-handed
//   filament  K_i A_l / pi                      Filament IndirectLight::Builder::irradiance(3, sh)
//   unity     K_i A_l / pi m_i                  Unity SphericalHarmonicsL2 / ShadeSH9
//   glsl/hlsl the matrices M of sh.h            probeIrradiance(n) = E(n) in the glTF frame
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include <probe/envmap_layout.h>
#include <probe/error.h>
#include <probe/sh.h>
#include <probe/sun.h>

namespace probe {

/// The `--format` values of shproject.
enum class ShProfile { Json, ThreeJs, Gltf, Babylon, Filament, Unity, Glsl, Hlsl };

/// Unity's world frame relative to glTF's (`--unity-frame`):
/// - GltfImport (default, "gltf-import"): UnityGLTF's import, x negated (m = m_x);
/// - Skybox ("skybox"): Unity's panoramic skybox of the same lat-long file (m = m_z).
enum class UnityFrame { GltfImport, Skybox };

/// "json", "threejs", "gltf", "babylon", "filament", "unity", "glsl", "hlsl" (exact, lowercase);
/// std::nullopt for anything else.
std::optional<ShProfile> parseShProfile(std::string_view name);

/// The `--format` name of a profile (the inverse of parseShProfile).
std::string_view shProfileName(ShProfile p);

/// True for the profiles whose output is the JSON document {"generator", "convention",
/// "profile", "data"}: every profile except filament, glsl and hlsl (which are plain text).
bool shProfileIsJson(ShProfile p);

/// "gltf-import" or "skybox" (exact); std::nullopt otherwise.
std::optional<UnityFrame> parseUnityFrame(std::string_view name);

/// The `--unity-frame` name of a frame.
std::string_view unityFrameName(UnityFrame f);

/// How the engine of a profile reads a lat-long file (docs/profiles.md#engine-mappings): threejs
/// and gltf the gltf convention (three.js's equirectUv, the Khronos glTF tools), babylon the gltf
/// convention turned -90 degrees about +Y (Babylon.js's HDRCubeTexture: +Z at the centre), filament
/// the openexr convention (cmgen); nullopt for the profiles without one (json, unity, glsl, hlsl).
std::optional<LatLongReading> shProfileReading(ShProfile p);

/// Per-coefficient factors f_i (i = 0..8) of the coefficient-based profiles: f_i * L_i is what
/// the profile stores (docs/profiles.md). `frame` matters only for ShProfile::Unity. For Json the
/// factors are 1 (the radiance itself). Glsl and Hlsl store matrices, not scaled coefficients:
/// their factors are reported as 0 (no per-coefficient description exists).
std::array<double, 9> shProfileFactors(ShProfile p, UnityFrame frame = UnityFrame::GltfImport);

/// The `data` member of a JSON profile (shProfileIsJson) from windowed glTF-frame radiance
/// coefficients, as structured JSON (the same values renderShProfile() prints).
/// Errors: those of renderShProfile(); InvalidArgument for a text profile (filament, glsl, hlsl).
Result<nlohmann::ordered_json> shProfileData(ShProfile p, const ShCoeffs& radiance,
                                             UnityFrame frame = UnityFrame::GltfImport);

/// The sun in the engine's own form (docs/profiles.md#the-sun), for the "sun" member of a JSON
/// profile document: gltf a KHR_lights_punctual directional light and the node rotation that aims
/// it; threejs a DirectionalLight (position toward the sun, target the origin); babylon a
/// DirectionalLight in its left-handed frame; unity a directional Light's forward and rotation in
/// the frame of `frame`. Errors: InvalidArgument for json and the text profiles (no sun form).
Result<nlohmann::ordered_json> shProfileSun(ShProfile p, const Sun& sun, UnityFrame frame = UnityFrame::GltfImport);

/// The unit quaternion (x, y, z, w) of the shortest rotation taking unit vector `from` to unit
/// vector `to` (a half turn about an axis perpendicular to both when they are opposite).
glm::dvec4 rotationBetween(const glm::dvec3& from, const glm::dvec3& to);

/// Renders a profile from windowed glTF-frame radiance coefficients (`radiance.order` >= 2; only
/// bands 0..2 are used, higher bands are ignored).
/// - JSON profiles: the compact JSON text of shProfileData() (ShDocument::toProfileJson wraps it):
///   json      9 x [r,g,b] bare radiance L_i (shproject writes the full document itself);
///   threejs   27 numbers, coefficient-major [L0r, L0g, L0b, L1r, ...];
///   gltf      {"irradianceCoefficients": 9 x [r,g,b], "intensity": 1, "rotation": [0,0,0,1]};
///   babylon   9 x [r,g,b];
///   unity     {"sh": 3 x 9 ([rgb][i]), "SHAr", "SHAg", "SHAb", "SHBr", "SHBg", "SHBb", "SHC":
///             4 numbers each} (Unity's GetShaderConstantsFromNormalizedSH packing of "sh").
/// - filament: the 9 lines of cmgen's sh.txt, `(r, g, b); // L00, irradiance, pre-scaled base`
///   (names L00 L1-1 L10 L11 L2-2 L2-1 L20 L21 L22), each ending in '\n'.
/// - glsl / hlsl: a complete drop-in function `vec3 PREFIXIrradiance(vec3 n)` /
///   `float3 PREFIXIrradiance(float3 n)` returning E(n) = (n,1)^T M (n,1) in the glTF frame, its
///   three matrices named PREFIXMr, PREFIXMg, PREFIXMb (PREFIX = `shader_prefix`, default "probe";
///   docs/profiles.md#shader-names).
/// Numbers are printed at round-trip precision, independent of the C++ and C locales; every
/// number in GLSL/HLSL text has a decimal point or an exponent (a float literal).
/// Errors: InvalidArgument when radiance.order < 2, when radiance.rgb has fewer than
/// shCoeffCount(radiance.order) entries, when a used coefficient is not finite, or (glsl, hlsl)
/// when `shader_prefix` fails isShaderPrefix().
/// Thread-safe; allocates only the result.
Result<std::string> renderShProfile(ShProfile p, const ShCoeffs& radiance, UnityFrame frame = UnityFrame::GltfImport,
                                    std::string_view shader_prefix = "probe");

/// Longest prefix of the generated shader identifiers.
constexpr size_t kMaxShaderPrefix = 64;

/// True when `prefix` can start the identifiers of a GLSL or HLSL profile: ASCII letters, digits
/// and '_', starting with a letter or '_', no "__" (reserved in GLSL and HLSL), not starting with
/// "gl_" (reserved in GLSL), at most kMaxShaderPrefix characters.
bool isShaderPrefix(std::string_view prefix);

}  // namespace probe
