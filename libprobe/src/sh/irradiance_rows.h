// SPDX-License-Identifier: Apache-2.0
// The exact method's sum over a gltf lat-long input by rows (docs/irradiance.md#lat-long-rows).
#pragma once

#include <probe/irradiance.h>

#include <cmath>
#include <vector>

namespace probe::detail {

/// Whether all three channels of an RGB texel are finite (non-finite texels count as 0 in the
/// exact method under NonfinitePolicy::Zero).
inline bool finite3(const float* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

/// Closed-form texel moments of the gltf lat-long layout: for the cell theta in [t0, t1] (from
/// +Y), phi in [p0, p1], with d = (sin t cos p, cos t, sin t sin p) and dOmega = sin t dt dp:
///   int x = S2 (sin p1 - sin p0),  int y = (sin^2 t1 - sin^2 t0)/2 dphi,  int z = S2 (cos p0 - cos p1),
///   Omega = (cos t0 - cos t1) dphi, where S2 = int sin^2 t dt. Differences are written as products
/// (sin a - sin b = 2 cos((a+b)/2) sin((a-b)/2), ...) to avoid cancellation.
struct LatLongMoments {
    std::vector<double> row_s2, row_y, row_omega;  ///< per row: S2, (sin^2 t1 - sin^2 t0)/2, cos t0 - cos t1
    std::vector<double> col_x, col_z;              ///< per column: sin p1 - sin p0, cos p0 - cos p1
    double dphi = 0.0;
};

LatLongMoments latLongMoments(int w, int h);

/// E(n) = sum_i w_i max(0, n . a_i) over the texels of a gltf lat-long map with the samples that
/// cosineSamples() makes at full resolution (w_i = L_i Omega_i, a_i the texel's mean direction),
/// summed row by row: in a row every a_i has the same polar component and length, so n . a_i is
/// A + B cos(phi_i - psi) and the texels above the horizon are one cyclic run of the row, summed
/// from prefix sums of L, L cos(phi) and L sin(phi).
class LatLongRows {
public:
    /// Whether the rows apply: a gltf lat-long input at full resolution (prefilter 1) with an
    /// orthogonal transform (frameTransform() gives rotations and reflections).
    static bool applies(const EnvLayout& in, const ExactOptions& opt);

    /// Preconditions: applies(in, opt); the input passed cosineSamples()' checks (non-finite
    /// texels count as 0 here, as under NonfinitePolicy::Zero).
    LatLongRows(const EnvLayout& in, const float* rgb, const ExactOptions& opt);

    /// E(n) for a unit normal n (world frame), per channel.
    glm::dvec3 irradiance(const glm::dvec3& n) const;

    /// E of `count` normals into out[0..count): the same values as one at a time (each normal adds
    /// its rows in order), faster for neighbouring normals (a row's sums are read once for all).
    void irradiance(const glm::dvec3* normals, size_t count, glm::dvec3* out) const;

private:
    struct Sums {
        double v[9];  // per channel c: sum L_c, sum L_c cos(phi), sum L_c sin(phi) at 3c, 3c + 1, 3c + 2
    };
    void addTexel(Sums& s, int row, long long j) const;   // texel j of a row (non-finite: 0)
    Sums prefix(int row, long long k) const;              // sums over the texels [0, k) of a row, k in [0, W]
    Sums run(int row, long long j0, long long j1) const;  // the cyclic run [j0, j1], unwrapped

    int m_w = 0, m_h = 0, m_block = 1, m_blocks = 0;
    const float* m_rgb = nullptr;
    glm::dmat3 m_inverse{1.0};
    std::vector<double> m_cos, m_sin;            // per column
    std::vector<double> m_omega, m_radius, m_y;  // per row: solid angle, |a_xz|, a_y
    std::vector<Sums> m_prefix;                  // per row, per block start (m_blocks + 1)
};

}  // namespace probe::detail
