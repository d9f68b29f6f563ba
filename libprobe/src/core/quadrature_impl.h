// SPDX-License-Identifier: Apache-2.0
// Gauss-Legendre nodes and weights on [-1, 1] (Newton iteration on P_n, Golub-Welsch-free).
#pragma once

#include <array>
#include <cmath>
#include <mutex>
#include <numbers>
#include <vector>

namespace probe {

struct GaussLegendreRule {
    std::vector<double> x, w;
};

/// The n-point rule computed (Newton iteration on P_n from Tricomi's initial guesses).
inline GaussLegendreRule makeGaussLegendre(int m) {
    // P_m(z) by the three-term recurrence; also gives P_{m-1}(z) for the derivative.
    auto legendre = [m](double z, double& p_m1) {
        double p0 = 1.0, p1 = 0.0;
        for (int k = 1; k <= m; ++k) {
            const double p2 = p1;
            p1 = p0;
            p0 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p2) / k;
        }
        p_m1 = p1;
        return p0;
    };
    GaussLegendreRule r;
    r.x.resize(m);
    r.w.resize(m);
    for (int i = 0; i < (m + 1) / 2; ++i) {
        double z = std::cos(std::numbers::pi * (i + 0.75) / (m + 0.5)), p_m1 = 0.0;
        for (int it = 0; it < 100; ++it) {
            const double p = legendre(z, p_m1);
            const double dz = p / (m * (z * p - p_m1) / (z * z - 1.0));
            z -= dz;
            if (std::abs(dz) < 1e-16) break;
        }
        // The derivative again at the converged node, for the weight.
        const double p = legendre(z, p_m1);
        const double dp = m * (z * p - p_m1) / (z * z - 1.0);
        const double w = 2.0 / ((1.0 - z * z) * dp * dp);
        r.x[i] = -z;
        r.x[m - 1 - i] = z;
        r.w[i] = w;
        r.w[m - 1 - i] = w;
    }
    if (m % 2 == 1) r.x[m / 2] = 0.0;
    return r;
}

/// The n-point rule, 1 <= n <= 64; exact for polynomials of degree 2n - 1. Thread-safe; each
/// rule is computed on its first use (a process pays only for the rules it needs).
inline const GaussLegendreRule& gaussLegendre(int n) {
    static std::array<GaussLegendreRule, 65> rules;
    static std::array<std::once_flag, 65> once;
    std::call_once(once[n], [n] { rules[n] = makeGaussLegendre(n); });
    return rules[n];
}

}  // namespace probe
