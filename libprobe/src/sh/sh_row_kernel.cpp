// SPDX-License-Identifier: Apache-2.0
// The exact lat-long row loop (see sh_row_kernel.h), written once with GCC/Clang vector
// extensions and compiled three times: for the baseline x86-64 ISA, with target("avx2"), and
// with target("avx512f,avx512vl") — still 4-lane (256-bit) vectors, but 32 vector registers,
// so none of the 3 * (K + 1) accumulators spills — the widest the CPU has picked at run time.
// No build may contract a * b + c into an FMA (this file is compiled with -ffp-contract=off;
// AVX-512F has FMA instructions), which keeps the three bit-identical.
#include "sh/sh_row_kernel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace probe::detail {

namespace {

typedef float F4 __attribute__((vector_size(16)));
typedef int I4 __attribute__((vector_size(16)));
typedef double D4 __attribute__((vector_size(32)));

// Two-vector shuffle with constant indices (0..3 from a, 4..7 from b).
#if defined(__clang__)
#define PROBE_SHUFFLE(a, b, i0, i1, i2, i3) __builtin_shufflevector(a, b, i0, i1, i2, i3)
#else
#define PROBE_SHUFFLE(a, b, i0, i1, i2, i3) __builtin_shuffle(a, b, I4{i0, i1, i2, i3})
#endif

constexpr float kDefaultInfClamp = 65504.0f;  // largest half float: what an HDR file can hold

std::atomic<int> g_widest{int(RowKernelIsa::Avx512)};  // test hook: limitRowKernel()

// The largest float <= clamp_max: values at or below it are never clamped, so the vector
// path can skip the policy for them; anything above takes the exact scalar path.
float clampThreshold(double clamp_max) {
    if (clamp_max >= double(std::numeric_limits<float>::max())) return std::numeric_limits<float>::max();
    float c = float(clamp_max);
    if (double(c) > clamp_max) c = std::nextafter(c, -std::numeric_limits<float>::infinity());
    return c;
}

inline bool allSet(I4 m) {
    uint64_t a, b;
    std::memcpy(&a, &m, 8);
    std::memcpy(&b, reinterpret_cast<const char*>(&m) + 8, 8);
    return (a & b) == ~uint64_t(0);
}

// Applies the policy to one pixel in place; counts it.
inline void sanitizePixel(float* v, int x, const RowPolicy& policy, RowSums& out) {
    bool nf = false;
    for (int c = 0; c < 3; ++c) v[c] = sanitizeRadiance(v[c], policy, nf);
    if (nf) {
        if (out.nonfinite == 0) out.first_nonfinite_x = x;
        ++out.nonfinite;
    }
}

template <int K>
__attribute__((always_inline)) inline void rowBody(const float* row, const RowTables& tab, const RowPolicy& policy,
                                                   RowSums& out) {
    const int w = tab.width();
    const int groups = w / 4;
    const double* t = tab.grouped();
    const bool clamping = policy.clamp_max > 0;
    const float lim_s = clamping ? clampThreshold(policy.clamp_max) : 0.0f;
    const F4 lim = {lim_s, lim_s, lim_s, lim_s};
    const F4 zero = {0.0f, 0.0f, 0.0f, 0.0f};
    constexpr float kInf = std::numeric_limits<float>::infinity();
    F4 mn[3], mx[3];
    for (int c = 0; c < 3; ++c) {
        mn[c] = F4{kInf, kInf, kInf, kInf};
        mx[c] = -mn[c];
    }
    I4 neg = {0, 0, 0, 0};
    D4 acc[K + 1][3];
    for (int k = 0; k <= K; ++k)
        for (int c = 0; c < 3; ++c) acc[k][c] = D4{0.0, 0.0, 0.0, 0.0};

    for (int g = 0; g < groups; ++g) {
        float tmp[12];
        const float* p = row + size_t(12) * g;
        F4 x0, x1, x2;
        std::memcpy(&x0, p, sizeof x0);
        std::memcpy(&x1, p + 4, sizeof x1);
        std::memcpy(&x2, p + 8, sizeof x2);
        // x - x is 0 exactly for finite x (NaN for NaN and +-Inf).
        I4 ok = ((x0 - x0) == zero) & ((x1 - x1) == zero) & ((x2 - x2) == zero);
        if (clamping) ok &= (x0 <= lim) & (x1 <= lim) & (x2 <= lim);
        if (!allSet(ok)) {
            std::memcpy(tmp, p, sizeof tmp);
            for (int q = 0; q < 4; ++q) sanitizePixel(tmp + 3 * q, 4 * g + q, policy, out);
            std::memcpy(&x0, tmp, sizeof x0);
            std::memcpy(&x1, tmp + 4, sizeof x1);
            std::memcpy(&x2, tmp + 8, sizeof x2);
        }
        // x0 = r0 g0 b0 r1 | x1 = g1 b1 r2 g2 | x2 = b2 r3 g3 b3  ->  planar r, g, b
        const F4 rt = PROBE_SHUFFLE(x0, x1, 0, 3, 6, 0);
        const F4 gt = PROBE_SHUFFLE(x0, x1, 1, 4, 7, 0);
        const F4 bt = PROBE_SHUFFLE(x0, x1, 2, 5, 0, 0);
        const F4 v[3] = {PROBE_SHUFFLE(rt, x2, 0, 1, 2, 5), PROBE_SHUFFLE(gt, x2, 0, 1, 2, 6),
                         PROBE_SHUFFLE(bt, x2, 0, 1, 4, 7)};
        neg += (v[0] < zero) | (v[1] < zero) | (v[2] < zero);  // -1 per negative pixel
        D4 d[3];
        for (int c = 0; c < 3; ++c) {
            mn[c] = v[c] < mn[c] ? v[c] : mn[c];
            mx[c] = v[c] > mx[c] ? v[c] : mx[c];
            d[c] = __builtin_convertvector(v[c], D4);
            acc[0][c] += d[c];
        }
        const double* tg = t + size_t(g) * K * 4;
        for (int k = 0; k < K; ++k) {
            D4 tv;
            std::memcpy(&tv, tg + 4 * k, sizeof tv);
            for (int c = 0; c < 3; ++c) acc[k + 1][c] += d[c] * tv;
        }
    }

    for (int k = 0; k <= K; ++k)
        for (int c = 0; c < 3; ++c) out.s[k][c] = (acc[k][c][0] + acc[k][c][1]) + (acc[k][c][2] + acc[k][c][3]);
    for (int c = 0; c < 3; ++c) {
        out.min[c] = std::min(std::min(mn[c][0], mn[c][1]), std::min(mn[c][2], mn[c][3]));
        out.max[c] = std::max(std::max(mx[c][0], mx[c][1]), std::max(mx[c][2], mx[c][3]));
    }
    out.negative = -(long long)(neg[0]) - neg[1] - neg[2] - neg[3];

    // The last w mod 4 columns, in column order.
    const double* tt = tab.tail();
    for (int i = groups * 4; i < w; ++i) {
        float v[3] = {row[3 * i], row[3 * i + 1], row[3 * i + 2]};
        if (clamping || !(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])))
            sanitizePixel(v, i, policy, out);
        out.negative += (v[0] < 0.0f) | (v[1] < 0.0f) | (v[2] < 0.0f);
        const double* ti = tt + size_t(i - groups * 4) * K;
        for (int c = 0; c < 3; ++c) {
            out.min[c] = std::min(out.min[c], v[c]);
            out.max[c] = std::max(out.max[c], v[c]);
            out.s[0][c] += double(v[c]);
            for (int k = 0; k < K; ++k) out.s[k + 1][c] += double(v[c]) * ti[k];
        }
    }
}

#define PROBE_ROW_KERNEL_SWITCH                                   \
    switch (tab.tables()) {                                       \
        case 0:                                                   \
            rowBody<0>(row, tab, policy, out);                    \
            break;                                                \
        case 2:                                                   \
            rowBody<2>(row, tab, policy, out);                    \
            break;                                                \
        case 4:                                                   \
            rowBody<4>(row, tab, policy, out);                    \
            break;                                                \
        case 6:                                                   \
            rowBody<6>(row, tab, policy, out);                    \
            break;                                                \
        case 8:                                                   \
            rowBody<8>(row, tab, policy, out);                    \
            break;                                                \
        case 10:                                                  \
            rowBody<10>(row, tab, policy, out);                   \
            break;                                                \
        case 12:                                                  \
            rowBody<12>(row, tab, policy, out);                   \
            break;                                                \
        case 14:                                                  \
            rowBody<14>(row, tab, policy, out);                   \
            break;                                                \
        case 16:                                                  \
            rowBody<16>(row, tab, policy, out);                   \
            break;                                                \
        default:                                                  \
            PROBE_ASSERT(false, "row kernel: unsupported order"); \
    }

void rowSumsBaseline(const float* row, const RowTables& tab, const RowPolicy& policy, RowSums& out) {
    PROBE_ROW_KERNEL_SWITCH
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PROBE_HAVE_X86_ROW_KERNELS 1
__attribute__((target("avx2"))) void rowSumsAvx2(const float* row, const RowTables& tab, const RowPolicy& policy,
                                                 RowSums& out) {
    PROBE_ROW_KERNEL_SWITCH
}

__attribute__((target("avx2,avx512f,avx512vl"))) void rowSumsAvx512(const float* row, const RowTables& tab,
                                                                    const RowPolicy& policy,
                                                                    RowSums& out){PROBE_ROW_KERNEL_SWITCH}

RowKernelIsa cpuWidest() {
    static const RowKernelIsa isa = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl")
                                        ? RowKernelIsa::Avx512
                                    : __builtin_cpu_supports("avx2") ? RowKernelIsa::Avx2
                                                                     : RowKernelIsa::Baseline;
    return isa;
}
#else
RowKernelIsa cpuWidest() { return RowKernelIsa::Baseline; }
#endif

}  // namespace

RowTables::RowTables(int w, int k)
    : m_w(w), m_k(k), m_grouped(size_t(w / 4) * k * 4, 0.0), m_tail(size_t(w % 4) * k, 0.0) {}

float sanitizeRadiance(float v, const RowPolicy& policy, bool& nonfinite) {
    if (!std::isfinite(v)) {
        nonfinite = true;
        switch (policy.nonfinite) {
            case NonfinitePolicy::Error:
            case NonfinitePolicy::Zero:
                return 0.0f;
            case NonfinitePolicy::Clamp: {
                if (std::isnan(v)) return 0.0f;
                const float lim = policy.clamp_max > 0 ? float(policy.clamp_max) : kDefaultInfClamp;
                return v > 0 ? lim : -lim;
            }
        }
    }
    if (policy.clamp_max > 0 && v > policy.clamp_max) return float(policy.clamp_max);
    return v;
}

void latlongRowSums(const float* row, const RowTables& tab, const RowPolicy& policy, RowSums& out) {
    out.negative = out.nonfinite = 0;
    out.first_nonfinite_x = -1;
    switch (activeRowKernel()) {
#ifdef PROBE_HAVE_X86_ROW_KERNELS
        case RowKernelIsa::Avx512:
            rowSumsAvx512(row, tab, policy, out);
            return;
        case RowKernelIsa::Avx2:
            rowSumsAvx2(row, tab, policy, out);
            return;
#endif
        default:
            rowSumsBaseline(row, tab, policy, out);
            return;
    }
}

void limitRowKernel(RowKernelIsa widest) { g_widest.store(int(widest), std::memory_order_relaxed); }

RowKernelIsa activeRowKernel() {
    return RowKernelIsa(std::min(int(cpuWidest()), g_widest.load(std::memory_order_relaxed)));
}

}  // namespace probe::detail
