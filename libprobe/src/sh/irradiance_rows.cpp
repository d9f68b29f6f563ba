// SPDX-License-Identifier: Apache-2.0
// The exact method by rows of a gltf lat-long input (docs/irradiance.md#lat-long-rows).
//
// Every sample of row r has the direction a = (R_r cos(phi_j), Y_r, R_r sin(phi_j)) (its texel's
// mean direction) in the layout frame, so for a normal whose layout-frame image is m,
// m . a = A + B cos(phi_j - psi) with A = m_y Y_r, B = R_r |m_xz|, psi = atan2(m_z, m_x): the
// texels above the horizon are the whole row (A >= B), none of it (A <= -B), or the cyclic run
// of columns around psi where that is positive. The run's ends move little from one row to the
// next, so each row starts from the previous row's ends and steps until the sign changes; its
// sum is E = Omega_r (A S0 + R_r (m_x SC + m_z SS)) with S0, SC, SS the sums of L, L cos(phi),
// L sin(phi) over the run, from per-row prefix sums (double). The cost per normal is one pass
// over the rows plus the total movement of the run's ends, instead of the samples near the
// horizon one by one.
#include "sh/irradiance_rows.h"

#include <algorithm>
#include <cmath>

namespace probe::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr size_t kPrefixBudget = size_t(64) << 20;  // prefix sums at every texel up to this size

// x - sin(x) without cancellation for small x (series to x^11).
double xMinusSin(double x) {
    if (std::abs(x) > 0.1) return x - std::sin(x);
    double x2 = x * x;
    return x * x2 * (1.0 / 6 - x2 * (1.0 / 120 - x2 * (1.0 / 5040 - x2 * (1.0 / 362880 - x2 / 39916800.0))));
}

}  // namespace

LatLongMoments latLongMoments(int w, int h) {
    LatLongMoments m;
    m.dphi = 2.0 * kPi / w;
    m.row_s2.resize(h);
    m.row_y.resize(h);
    m.row_omega.resize(h);
    for (int j = 0; j < h; ++j) {
        double t0 = kPi * j / h, t1 = kPi * (j + 1) / h, tc = 0.5 * (t0 + t1);
        double st = std::sin(tc);
        // S2 = dt/2 - cos(t0+t1) sin(dt)/2 = (dt - sin dt)/2 + sin(dt) sin^2(tc)
        m.row_s2[j] = 0.5 * xMinusSin(t1 - t0) + std::sin(t1 - t0) * st * st;
        m.row_y[j] = 0.5 * std::sin(t0 + t1) * std::sin(t1 - t0);
        m.row_omega[j] = 2.0 * st * std::sin(0.5 * (t1 - t0));
    }
    m.col_x.resize(w);
    m.col_z.resize(w);
    const double half = std::sin(0.5 * m.dphi);
    for (int i = 0; i < w; ++i) {
        double pc = 2.0 * kPi * ((i + 0.5) / w - 0.5);
        m.col_x[i] = 2.0 * std::cos(pc) * half;
        m.col_z[i] = 2.0 * std::sin(pc) * half;
    }
    return m;
}

bool LatLongRows::applies(const EnvLayout& in, const ExactOptions& opt) {
    if (in.layout != Layout::LatLong || in.convention != LatLongConvention::Gltf || opt.prefilter != 1) return false;
    const glm::dmat3 g = glm::transpose(opt.transform) * opt.transform;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            if (std::abs(g[c][r] - (c == r ? 1.0 : 0.0)) > 1e-12) return false;
    return true;
}

LatLongRows::LatLongRows(const EnvLayout& in, const float* rgb, const ExactOptions& opt)
    : m_w(in.width), m_h(in.height), m_rgb(rgb), m_inverse(glm::transpose(opt.transform)) {
    const LatLongMoments mo = latLongMoments(m_w, m_h);
    // Three turns of columns, [-W, 2W) at index j + W, so that runs around any column need no
    // wrapping of their index.
    m_cos.resize(3 * size_t(m_w));
    m_sin.resize(3 * size_t(m_w));
    for (int i = 0; i < m_w; ++i) {
        const double pc = 2.0 * kPi * ((i + 0.5) / m_w - 0.5);
        for (int t = 0; t < 3; ++t)
            m_cos[size_t(t) * m_w + i] = std::cos(pc), m_sin[size_t(t) * m_w + i] = std::sin(pc);
    }
    // a = moment / Omega: (S2 * 2 sin(dphi/2) cos(phi), row_y dphi, S2 * 2 sin(dphi/2) sin(phi)) / Omega.
    const double half = std::sin(0.5 * mo.dphi);
    for (int r = 0; r < m_h; ++r) {
        const double omega = mo.row_omega[size_t(r)] * mo.dphi;
        m_omega.push_back(omega);
        m_radius.push_back(mo.row_s2[size_t(r)] * 2.0 * half / omega);
        m_y.push_back(mo.row_y[size_t(r)] * mo.dphi / omega);
    }
    while (sizeof(Sums) * (size_t(m_w) / size_t(m_block) + 1) * size_t(m_h) > kPrefixBudget && m_block < m_w)
        m_block *= 2;
    m_blocks = (m_w + m_block - 1) / m_block;
    m_prefix.resize(size_t(m_blocks + 1) * size_t(m_h));
    for (int r = 0; r < m_h; ++r) {
        Sums acc{};
        Sums* row = &m_prefix[size_t(r) * size_t(m_blocks + 1)];
        for (int j = 0; j < m_w; ++j) {
            if (j % m_block == 0) row[j / m_block] = acc;
            addTexel(acc, r, j);
        }
        row[m_blocks] = acc;
    }
}

void LatLongRows::addTexel(Sums& s, int row, long long j) const {
    const float* p = m_rgb + (size_t(row) * m_w + size_t(j)) * 3;
    if (!finite3(p)) return;
    for (int c = 0; c < 3; ++c) {
        s.v[3 * c] += p[c];
        s.v[3 * c + 1] += p[c] * m_cos[size_t(j + m_w)];
        s.v[3 * c + 2] += p[c] * m_sin[size_t(j + m_w)];
    }
}

LatLongRows::Sums LatLongRows::prefix(int row, long long k) const {
    const Sums* sums = &m_prefix[size_t(row) * size_t(m_blocks + 1)];
    if (k == m_w) return sums[m_blocks];
    const long long b = k / m_block;
    Sums s = sums[b];
    for (long long j = b * m_block; j < k; ++j) addTexel(s, row, j);
    return s;
}

LatLongRows::Sums LatLongRows::run(int row, long long j0, long long j1) const {
    // Unwrapped prefix: F(k + W) = F(k) + total.
    const Sums& total = m_prefix[size_t(row) * size_t(m_blocks + 1) + size_t(m_blocks)];
    auto unwrapped = [&](long long k) {  // k in [-W, 2W]
        const int q = k < 0 ? -1 : k > m_w ? 1 : 0;
        Sums s = prefix(row, k - q * m_w);
        if (q != 0)
            for (int t = 0; t < 9; ++t) s.v[t] += q * total.v[t];
        return s;
    };
    const Sums a = unwrapped(j1 + 1), b = unwrapped(j0);
    Sums d;
    for (int t = 0; t < 9; ++t) d.v[t] = a.v[t] - b.v[t];
    return d;
}

glm::dvec3 LatLongRows::irradiance(const glm::dvec3& n) const {
    glm::dvec3 e;
    irradiance(&n, 1, &e);
    return e;
}

void LatLongRows::irradiance(const glm::dvec3* normals, size_t count, glm::dvec3* out) const {
    // Rows outside, normals inside: a row's prefix sums stay in cache while every normal of the
    // batch takes its run from them; each normal still adds its rows in order.
    struct State {
        glm::dvec3 m;
        double rho;
        long long jc, lo, hi;  // the previous row's run [lo, hi] (unwrapped); hi < lo: none
    };
    std::vector<State> st(count);
    for (size_t k = 0; k < count; ++k) {
        const glm::dvec3 m = m_inverse * normals[k];
        const double psi = std::atan2(m.z, m.x);
        // The column nearest psi, where m . a is largest in every row.
        const long long jc = std::clamp<long long>(std::llround((psi / (2.0 * kPi) + 0.5) * m_w - 0.5), 0, m_w) % m_w;
        st[k] = {m, std::hypot(m.x, m.z), jc, 0, -1};
        out[k] = glm::dvec3(0.0);
    }
    const long long half = m_w / 2;
    for (int r = 0; r < m_h; ++r) {
        const double R = m_radius[size_t(r)], Y = m_y[size_t(r)], w = m_omega[size_t(r)];
        const Sums& total = m_prefix[size_t(r) * size_t(m_blocks + 1) + size_t(m_blocks)];
        for (size_t k = 0; k < count; ++k) {
            State& q = st[k];
            const glm::dvec3& m = q.m;
            const double A = m.y * Y, B = q.rho * R;
            // Columns j in [-W, 2W) (runs stay within half a turn of jc in [0, W)).
            auto f = [&](long long j) { return A + R * (m.x * m_cos[size_t(j + m_w)] + m.z * m_sin[size_t(j + m_w)]); };
            Sums s;
            if (A >= B) {
                s = total;
                q.lo = 0, q.hi = -1;
            } else if (A <= -B || !(f(q.jc) > 0)) {
                q.lo = 0, q.hi = -1;
                continue;
            } else {
                // Ends of the run around jc: the largest hi and smallest lo with f > 0, within
                // half a turn of jc; started from the previous row's ends, or from the closed form.
                const long long jc = q.jc;
                long long lo = q.lo, hi = q.hi;
                if (hi < lo) {
                    const double beta = std::acos(std::clamp(-A / B, -1.0, 1.0)) * m_w / (2.0 * kPi);
                    hi = jc + (long long)beta, lo = jc - (long long)beta;
                }
                hi = std::clamp(hi, jc, jc + half), lo = std::clamp(lo, jc - half, jc);
                while (hi > jc && !(f(hi) > 0)) --hi;
                while (hi < jc + half && f(hi + 1) > 0) ++hi;
                while (lo < jc && !(f(lo) > 0)) ++lo;
                while (lo > jc - half && f(lo - 1) > 0) --lo;
                q.lo = lo, q.hi = hi;
                s = run(r, lo, std::min(hi, lo + m_w - 1));
            }
            for (int c = 0; c < 3; ++c)
                out[k][c] += w * (A * s.v[3 * c] + R * (m.x * s.v[3 * c + 1] + m.z * s.v[3 * c + 2]));
        }
    }
}

}  // namespace probe::detail
