// SPDX-License-Identifier: Apache-2.0
// Morton (Z-order) codes of 2D cell coordinates, for the quadtrees of the exact irradiance and the
// specular prefilter.
#pragma once

#include <cstdint>

namespace probe::detail {

/// Interleaves the low 16 bits of x with zeros (bit k -> bit 2k).
inline uint32_t spreadBits16(uint32_t x) {
    x &= 0xffffu;
    x = (x | (x << 8)) & 0x00ff00ffu;
    x = (x | (x << 4)) & 0x0f0f0f0fu;
    x = (x | (x << 2)) & 0x33333333u;
    x = (x | (x << 1)) & 0x55555555u;
    return x;
}

/// The Morton code of cell (i, j), i and j below 2^16: an aligned range of 4^m codes is a square
/// block of 2^m x 2^m cells, and the four children of cell (i, j) one level finer are codes
/// 4 * morton(i, j) + 0..3.
inline uint32_t morton(uint32_t i, uint32_t j) { return spreadBits16(i) | (spreadBits16(j) << 1); }

}  // namespace probe::detail
