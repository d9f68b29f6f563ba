// SPDX-License-Identifier: Apache-2.0
// KTX 2.0 cube maps with mip levels (Khronos KTX File Format Specification 2.0), written and read
// by libprobe itself: no supercompression, one basic data format descriptor (docs/specular.md#ktx2).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <probe/error.h>

namespace probe {

/// RGBA16F (VK 97), RGBA32F (VK 109), B10G11R11 unsigned float (VK 122, no alpha).
enum class KtxPixelFormat { Rgba16f, Rgba32f, B10g11r11 };
std::string_view ktxPixelFormatName(KtxPixelFormat f);  ///< "rgba16f", "rgba32f", "b10g11r11"
std::optional<KtxPixelFormat> parseKtxPixelFormat(std::string_view name);

/// A float as an unsigned float of 5 exponent bits (bias 15) and `mantissa_bits` (6 for the
/// 11-bit, 5 for the 10-bit format), rounded to nearest, ties to even. Negative values and
/// NaN give 0; values above the largest finite (65024 for 11 bits, 64512 for 10) and +Inf give
/// the largest finite, never Inf (docs/specular.md#ktx2).
uint32_t packUfloat(float v, int mantissa_bits);
/// VK_FORMAT_B10G11R11_UFLOAT_PACK32: R in bits 0..10, G in 11..21, B (10 bits) in 22..31.
uint32_t packB10G11R11(float r, float g, float b);

/// One mip level of a cube: six faces (+X -X +Y -Y +Z -Z) of size x size RGB floats, face-major,
/// row 0 on top (stored with KTXorientation "rd"); alpha is written as 1.
struct KtxCubeLevel {
    int size = 0;
    std::vector<float> rgb;
};

/// The bytes of a KTX2 cube file: level 0 first in the level index, data from the smallest level
/// up, each level's faces in order. `key_values` are added to KTXorientation and KTXwriter
/// (sorted by key as the specification requires).
/// Errors: InvalidArgument (no level, a level that is not half the previous, data of the wrong size).
Result<std::vector<uint8_t>> encodeKtx2Cube(const std::vector<KtxCubeLevel>& levels, KtxPixelFormat format,
                                            const std::vector<std::pair<std::string, std::string>>& key_values);

/// A KTX2 cube read back (the formats encodeKtx2Cube writes), RGB as float.
struct KtxCube {
    KtxPixelFormat format = KtxPixelFormat::Rgba16f;
    std::vector<KtxCubeLevel> levels;
    std::vector<std::pair<std::string, std::string>> key_values;
};

/// Parses the bytes of a KTX2 cube. Errors: InputInvalid (bad identifier, not a cube, a format
/// or supercompression it does not read, offsets outside the file).
Result<KtxCube> decodeKtx2Cube(const std::vector<uint8_t>& bytes);

/// Reads and decodes the KTX2 cube file `path` (a regular file of at most `max_bytes`).
/// Errors: InputUnreadable (missing, a directory, not a regular file, unreadable), InputInvalid
/// (larger than max_bytes, or what decodeKtx2Cube refuses, the message prefixed "KTX2: "), with
/// Error::path set.
Result<KtxCube> readKtx2CubeFile(const std::string& path, uint64_t max_bytes = uint64_t(1) << 30);

}  // namespace probe
