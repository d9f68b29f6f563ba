// SPDX-License-Identifier: Apache-2.0
// SplitMix64: a fixed, platform-independent random stream for tests (std:: distributions are
// not portable across standard libraries).
#pragma once

#include <cstdint>

namespace probe::test {

struct SplitMix64 {
    uint64_t s;
    double uniform() {  // [-1, 1)
        uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return 2.0 * static_cast<double>(z >> 11) * 0x1.0p-53 - 1.0;
    }
};

}  // namespace probe::test
