// SPDX-License-Identifier: Apache-2.0
// ExrImage: the plain data of an image that is to be written as EXR (planar float channels and
// header attributes). Algorithms return it (shadow maps, irradiance maps); the image module writes
// it (image_io.h: writeExr, writeExrAtomic). No I/O here (docs/architecture.md#modules).
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace probe {

/// The OpenEXR compressions (Debian's OpenEXR 3.1 has these ten). On float channels pxr24 is
/// lossy (it rounds to 24 bits), b44/b44a store float channels uncompressed, and dwaa/dwab are
/// lossless on channels other than R, G, B, Y, RY, BY (docs/shadowbake.md#compression).
enum class ExrCompression { None, Rle, Zips, Zip, Piz, Pxr24, B44, B44a, Dwaa, Dwab };

/// The command-line names, in enum order: none rle zips zip piz pxr24 b44 b44a dwaa dwab.
inline constexpr std::array<std::string_view, 10> kExrCompressionNames = {"none",  "rle", "zips", "zip",  "piz",
                                                                          "pxr24", "b44", "b44a", "dwaa", "dwab"};

inline std::string_view exrCompressionName(ExrCompression c) { return kExrCompressionNames[std::size_t(c)]; }

/// The compression called `name` (lower case, as kExrCompressionNames), or nullopt.
inline std::optional<ExrCompression> parseExrCompression(std::string_view name) {
    for (std::size_t k = 0; k < kExrCompressionNames.size(); ++k)
        if (kExrCompressionNames[k] == name) return ExrCompression(k);
    return std::nullopt;
}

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
    ExrCompression compression = ExrCompression::Zip;
    /// OpenEXR's compression threads: N, 0 = one per core, −1 = its global pool as it stands (as
    /// the last reader set it, or none).
    int threads = -1;
};

}  // namespace probe
