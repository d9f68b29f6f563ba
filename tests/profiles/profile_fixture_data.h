// SPDX-License-Identifier: Apache-2.0
// The fixed inputs of the profile consumer tests (tests/profiles, tests/js): a random radiance set
// and random unit normals from a fixed SplitMix64 stream, so the generator and the tests that
// compile its output agree without passing data around.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <probe/sh.h>

#include "test_rng.h"

namespace probe::profile_fixture {

constexpr int kNormalCount = 100;

using Rng = probe::test::SplitMix64;

/// Order-2 radiance with L00 = 3 +- 1 against |L_i| < 1 (i > 0): E stays positive for most but
/// not necessarily all normals, and every coefficient differs, so a swapped index or sign shows.
inline ShCoeffs radiance() {
    Rng rng{0x5EED0001};
    ShCoeffs c = ShCoeffs::zero(2);
    for (int i = 0; i < 9; ++i)
        for (int ch = 0; ch < 3; ++ch) c.rgb[i][ch] = (i == 0 ? 3.0 : 0.0) + rng.uniform();
    return c;
}

/// kNormalCount unit normals, uniform on the sphere (glTF frame).
inline std::vector<glm::dvec3> normals() {
    Rng rng{0x5EED0002};
    std::vector<glm::dvec3> n;
    for (int k = 0; k < kNormalCount; ++k) {
        const double z = rng.uniform(), phi = std::numbers::pi * rng.uniform(), r = std::sqrt(1.0 - z * z);
        n.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
    return n;
}

}  // namespace probe::profile_fixture
