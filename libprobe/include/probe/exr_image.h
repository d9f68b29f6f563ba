// SPDX-License-Identifier: Apache-2.0
// ExrImage: the plain data of an image that is to be written as EXR (planar float channels and
// header attributes). Algorithms return it (shadow maps, irradiance maps); the image module writes
// it (image_io.h: writeExr, writeExrAtomic). No I/O here (docs/architecture.md#modules).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace probe {

/// An EXR to write: float32 channels stored planar (channel c of pixel (x, y) is
/// data[c][y * width + x]), plus header attributes.
struct ExrImage {
    int width = 0;
    int height = 0;
    std::vector<std::string> channel_names;  ///< e.g. {"R","G","B"} or {"Z"}
    std::vector<std::vector<float>> data;    ///< one plane per channel
    std::map<std::string, std::string> string_attributes;
    std::map<std::string, float> float_attributes;
    std::map<std::string, glm::mat4> m44f_attributes;  ///< glm column-major, copied verbatim into M44f::x
    int envmap = -1;                                   ///< write the OpenEXR envmap attribute (0 latlong, 1 cube)
    bool zip_compression = true;
};

}  // namespace probe
