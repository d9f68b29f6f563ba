// SPDX-License-Identifier: Apache-2.0
// The oracle of the exact irradiance's hierarchical sum (docs/irradiance.md#exact-method): the full
// sum over every cosine sample, in long double, with the kernel's dot product.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/glm.hpp>

#include <probe/irradiance.h>

namespace probe::test {

/// e = sum_i w_i max(0, n.a_i) and scale = sum_i |w_i| max(0, n.a_i) (the scale of the 1e-9 bound;
/// equal to e for non-negative radiance), per channel.
inline void fullSumOracle(const CosineSamples& s, const glm::dvec3& n, glm::dvec3& e, glm::dvec3& scale) {
    long double acc[3] = {0, 0, 0}, mag[3] = {0, 0, 0};
    for (size_t i = 0; i < s.size(); ++i) {
        const double d = n.x * double(s.ax[i]) + n.y * double(s.ay[i]) + n.z * double(s.az[i]);
        if (!(d > 0.0)) continue;
        const double w[3] = {s.wr[i], s.wg[i], s.wb[i]};
        for (int c = 0; c < 3; ++c) {
            acc[c] += (long double)(d * w[c]);
            mag[c] += (long double)(d * std::abs(w[c]));
        }
    }
    e = glm::dvec3(double(acc[0]), double(acc[1]), double(acc[2]));
    scale = glm::dvec3(double(mag[0]), double(mag[1]), double(mag[2]));
}

/// The worst |exactIrradiance - full sum| / scale over the normals and channels (0 where both are
/// exactly 0, infinite where only the tree is not).
inline double worstTreeError(const CosineSamples& s, const std::vector<glm::dvec3>& normals) {
    const std::vector<glm::dvec3> e = exactIrradiance(s, normals);
    double worst = 0.0;
    for (size_t k = 0; k < normals.size(); ++k) {
        glm::dvec3 ref, scale;
        fullSumOracle(s, normals[k], ref, scale);
        for (int c = 0; c < 3; ++c) {
            const double d = std::abs(e[k][c] - ref[c]);
            worst = std::max(worst, scale[c] > 0.0 ? d / scale[c] : (d > 0.0 ? INFINITY : 0.0));
        }
    }
    return worst;
}

}  // namespace probe::test
