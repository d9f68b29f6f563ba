// SPDX-License-Identifier: Apache-2.0
// Private: the hot loop of the exact gltf lat-long projection (sh_projection.cpp).
//
// For one row of float RGB pixels it applies the non-finite / clamp policy, gathers the row's
// statistics, and forms the 1 + K sums  S_0 = sum_i L_i  and  S_k = sum_i L_i t_k(i)  (k = 1..K,
// K = 2 order: the column integrals of cos/sin(m phi)), in double. Columns are taken 4 at a
// time in 4 fixed lanes (lane = column mod 4) that are combined as (l0 + l1) + (l2 + l3), then
// the last w mod 4 columns are added in column order: the result depends only on the row, never
// on threads or chunking. The loop is built for the baseline (SSE2), AVX2 and AVX-512VL, and the
// widest the CPU has is chosen at run time; all do the same IEEE operations in the same order
// (multiply, then add: no FMA), so they give bit-identical sums on every x86-64 machine.
#pragma once

#include <cstddef>
#include <vector>

#include <probe/sh.h>

namespace probe::detail {

/// The per-row policy (ProjectOptions' nonfinite and clamp_max).
struct RowPolicy {
    NonfinitePolicy nonfinite = NonfinitePolicy::Error;
    double clamp_max = 0.0;  ///< > 0: clamp radiance to this
};

/// What one row gives.
struct RowSums {
    double s[2 * kMaxShOrder + 1][3];  ///< s[0] = plain sums, s[k] = sums against table k
    float min[3], max[3];              ///< over the sanitised values (+-inf for an empty row)
    long long negative = 0;            ///< pixels with a channel < 0 (after the policy)
    long long nonfinite = 0;           ///< pixels with a NaN/Inf channel (before the policy)
    int first_nonfinite_x = -1;
};

/// The column tables of one image width, in the layout the loop reads: for each group of 4
/// columns g, K tables of 4 lanes ([g][k-1][lane]); the last w mod 4 columns are kept apart
/// per column ([column][k-1]).
class RowTables {
public:
    /// Zero tables for w columns and K tables; fill them with at().
    RowTables(int w, int k);
    int width() const { return m_w; }
    int tables() const { return m_k; }
    /// Table t (1..K) of column i.
    double& at(int i, int t) {
        const int groups = m_w / 4;
        return i < 4 * groups ? m_grouped[(size_t(i / 4) * m_k + (t - 1)) * 4 + i % 4]
                              : m_tail[size_t(i - 4 * groups) * m_k + (t - 1)];
    }
    const double* grouped() const { return m_grouped.data(); }
    const double* tail() const { return m_tail.data(); }

private:
    int m_w = 0, m_k = 0;
    std::vector<double> m_grouped, m_tail;
};

/// Sanitises one value under the policy: NaN/Inf -> 0 (error, zero) or +-clamp (clamp; NaN -> 0;
/// the clamp is clamp_max when > 0, else 65504, the largest half float); finite values above
/// clamp_max (when > 0) -> clamp_max. Sets `nonfinite` when v was NaN/Inf.
float sanitizeRadiance(float v, const RowPolicy& policy, bool& nonfinite);

/// One row: `row` holds tables.width() RGB triples.
void latlongRowSums(const float* row, const RowTables& tables, const RowPolicy& policy, RowSums& out);

/// The builds of the loop, narrowest first.
enum class RowKernelIsa { Baseline = 0, Avx2 = 1, Avx512 = 2 };
/// Test hook: the widest build latlongRowSums may use (default Avx512; the CPU must have it too).
void limitRowKernel(RowKernelIsa widest);
/// The build latlongRowSums uses now: the widest the CPU has, within limitRowKernel().
RowKernelIsa activeRowKernel();

}  // namespace probe::detail
