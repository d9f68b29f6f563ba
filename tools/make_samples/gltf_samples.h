// SPDX-License-Identifier: Apache-2.0
// The glTF 2.0 sample scenes of data_samples/: a 10 x 10 m ground quad, a 1 m box standing on
// it, a camera, and zero or one KHR_lights_punctual light (parameters in data_samples/README.md).
#pragma once

#include <string>

#include <probe/error.h>

namespace probe::samples {

enum class SceneLight { None, Directional, Spot, Point };

/// Writes `<dir>/<name>.gltf` (and, when `external_bin`, the shared `<dir>/ground_box.bin`;
/// otherwise the buffer is embedded as a base64 data URI). Written atomically.
/// Errors: ErrorCode::OutputFailed.
Status writeGroundBoxScene(const std::string& dir, const std::string& name, SceneLight light, bool external_bin);

}  // namespace probe::samples
