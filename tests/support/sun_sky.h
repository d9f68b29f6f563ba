// SPDX-License-Identifier: Apache-2.0
// Synthetic skies with a sun disc for the sun tests (docs/sun.md#tests): a smooth sky sampled at
// texel centres plus a uniform disc of known direction, radius and radiance, rasterised as the
// disc's coverage of each texel (16 x 16 sub-cells weighted by their solid-angle element). Layouts:
// gltf lat-long and the GL cube strip hstrip.
#pragma once

#include <cmath>
#include <vector>

#include <glm/glm.hpp>

#include <probe/envmap_layout.h>

namespace probe::test {

struct SunSky {
    EnvLayout layout;
    std::vector<float> sky;  ///< the sky alone
    std::vector<float> map;  ///< sky + sun
};

// A smooth, positive sky: a linear gradient with a mild quadratic term.
inline glm::dvec3 smoothSky(const glm::dvec3& d) {
    const double t = 0.6 + 0.3 * d.y + 0.1 * d.x - 0.05 * d.z + 0.1 * d.y * d.y;
    return glm::dvec3(0.8, 0.9, 1.0) * t;
}

// The direction of continuous position (x, y) in pixels (centres at +0.5) of a gltf lat-long or an hstrip.
inline glm::dvec3 stripOrLatlongDir(const EnvLayout& env, double x, double y) {
    constexpr double kPi = 3.14159265358979323846;
    if (env.layout == Layout::LatLong) {
        const double th = kPi * y / env.height, ph = 2.0 * kPi * (x / env.width - 0.5);
        return {std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)};
    }
    const int n = env.height;
    const int face = std::min(5, int(x / n));
    return cubeFaceDirection(face, (x - face * n) / n, y / n);
}

// Solid-angle element (up to a constant per layout) at position (x, y).
inline double stripOrLatlongWeight(const EnvLayout& env, double x, double y) {
    constexpr double kPi = 3.14159265358979323846;
    if (env.layout == Layout::LatLong) return std::sin(kPi * y / env.height);
    const int n = env.height;
    const int face = std::min(5, int(x / n));
    const double a = 2.0 * (x - face * n) / n - 1.0, b = 2.0 * y / n - 1.0;
    return 1.0 / std::pow(1.0 + a * a + b * b, 1.5);
}

/// The sky and sky + sun maps; `sun_dir` unit, `radius` radians, `radiance` the disc's.
inline SunSky makeSunSky(const EnvLayout& env, const glm::dvec3& sun_dir, double radius, const glm::dvec3& radiance) {
    SunSky s;
    s.layout = env;
    const size_t n = size_t(env.width) * env.height;
    s.sky.resize(3 * n);
    s.map.resize(3 * n);
    const double cos_r = std::cos(radius);
    constexpr int kSub = 16;
    for (int j = 0; j < env.height; ++j)
        for (int i = 0; i < env.width; ++i) {
            const TexelGeometry g = texelGeometry(env, 0, i, j);
            const glm::dvec3 sky = smoothSky(g.dir);
            double cover = 0.0;
            if (std::acos(std::clamp(glm::dot(g.dir, sun_dir), -1.0, 1.0)) < radius + 0.05) {
                double in = 0.0, all = 0.0;
                for (int b = 0; b < kSub; ++b)
                    for (int a = 0; a < kSub; ++a) {
                        const double x = i + (a + 0.5) / kSub, y = j + (b + 0.5) / kSub;
                        const double w = stripOrLatlongWeight(env, x, y);
                        all += w;
                        if (glm::dot(glm::normalize(stripOrLatlongDir(env, x, y)), sun_dir) >= cos_r) in += w;
                    }
                cover = in / all;
            }
            const size_t k = 3 * (size_t(j) * env.width + i);
            for (int c = 0; c < 3; ++c) {
                s.sky[k + c] = float(sky[c]);
                s.map[k + c] = float(sky[c] + cover * radiance[c]);
            }
        }
    return s;
}

}  // namespace probe::test
