// SPDX-License-Identifier: Apache-2.0
// Checks of a glTF 2.0 JSON document before tinygltf sees it (docs/shadowbake.md#scene):
// nesting depth, and every core property (and KHR_lights_punctual) against a table of its
// JSON type, array length, enumerated values, presence and, for indices, the array it indexes.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include <probe/error.h>

namespace probe::gltf {

/// Deepest array/object nesting accepted in a glTF JSON document (docs/shadowbake.md#scene).
constexpr int kMaxJsonDepth = 64;

/// Parses the JSON text of a glTF document, refusing nesting deeper than kMaxJsonDepth.
/// Errors: InputUnreadable (not JSON, not an object), InputInvalid (too deep).
Result<nlohmann::json> parseGltfJson(const std::string& text, const std::string& path);

/// Checks `doc` against the glTF 2.0 property table. Errors: InputInvalid naming the JSON path
/// (`materials[0].normalTexture.scale must be a number`).
Status checkGltfDocument(const nlohmann::json& doc, const std::string& path);

}  // namespace probe::gltf
