// SPDX-License-Identifier: Apache-2.0
// Streaming SH projection of environment maps.
//
// lat-long, both conventions (exact): in the polar frame about +Y the basis separates,
//   Yhat_lm(theta, phi) = N_lm P_l^|m|(cos theta) {cos, sin}(|m| phi),
// so the exact integral of Yhat_lm over the texel cell [theta0,theta1] x [phi0,phi1] is a row
// table  R_lm = N_lm ∫ P_l^|m|(cos t) sin t dt  times a column table  ∫ {cos,sin}(|m| p) dp.
// The column integrals are closed-form (built once); the row integrals, computed per row as it
// is projected, use composite Gauss-Legendre in theta (pieces of at most pi/32, 12 nodes: the
// integrand is a trigonometric polynomial of degree <= 9, so the rule is exact to rounding).
// Yhat_lm(d) = Y_lm(P d) with P = (x, z, y), and one exact band rotation D(T P) takes the result
// to the +Z-polar world basis (T = frame adjustments).
// The openexr convention (Imf::LatLongMap: pixel centres on the poles and on the seam) has the
// same θ×φ cells, except that the first and last rows are half cells (at the poles) and the first
// and last columns are the two halves of the cell across the seam; its direction
// (sin lon cos lat, sin lat, cos lon cos lat) is θ = π/2 - lat, φ = π/2 - lon in the +Y frame.
//
// Other layouts: w_lm = Y_lm(d_centre) Omega(texel) in the layout frame, then the band rotation
// D(T). This midpoint rule has an O(1/N^2) error per band (docs/sh.md gives the measured leakage).
//
// Determinism: each row's contribution is computed independently, in a fixed order of its own
// (column order, or for the exact lat-long loop 4 fixed column lanes: sh_row_kernel.h); rows
// are added to fixed 16-row blocks in row order and blocks are summed in order at the end.
#include <probe/sh.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

#include "core/quadrature_impl.h"
#include "sh/sh_row_kernel.h"

namespace probe {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kBlockRows = 16;

struct RowStats {
    glm::dvec3 min{std::numeric_limits<double>::infinity()};
    glm::dvec3 max{-std::numeric_limits<double>::infinity()};
    glm::dvec3 weighted{0.0};  // sum L Omega
    double solid_angle = 0.0;
    long long nonfinite = 0, negative = 0;
    int first_nonfinite_x = -1;
};

}  // namespace

struct ShProjector::Impl {
    EnvLayout env;
    ProjectOptions opt;
    int n = 9;
    bool exact_latlong = false;
    bool openexr = false;  // the openexr lat-long convention (else gltf)
    // exact lat-long tables
    double dphi = 0.0;                              // the width of a cell in phi (the m = 0 column integral)
    bool half_edge_columns = false;                 // openexr, w > 1: columns 0 and w-1 are dphi / 2 wide
    std::unique_ptr<detail::RowTables> row_tables;  // the same for k >= 1, as the row loop reads them
    detail::RowPolicy policy;
    std::unique_ptr<TexelGeometryTable> geometry;  // the other layouts: texel directions and solid angles
    // block accumulators: (image, block) -> n RGB sums
    int blocks_per_image = 0;
    std::vector<glm::dvec3> block_acc;
    ProjectionStats stats;
    bool stats_init = false;

    int stride() const { return 2 * opt.order + 1; }

    void buildLatLongTables() {
        const int w = env.width, order = opt.order;
        // Column tables, ∫ cos(m p) and ∫ sin(m p) over each cell, straight into the layout the
        // row loop reads; each cell edge's sin/cos(m p) serves the two cells that share it.
        row_tables = std::make_unique<detail::RowTables>(w, stride() - 1);
        // Cell edges in phi: gltf 2 pi (e / w - 1/2); openexr from -pi/2 (lon = pi) to 3 pi/2
        // (lon = -pi), interior edges half-way between the column centres pi/2 - lon_i.
        auto edge = [&](int e) {
            if (!openexr) return 2.0 * kPi * (double(e) / w - 0.5);
            if (e == 0) return -0.5 * kPi;
            if (e == w) return 1.5 * kPi;
            return -0.5 * kPi + kPi * (2.0 * e - 1.0) / (w - 1.0);
        };
        dphi = openexr ? (w > 1 ? 2.0 * kPi / (w - 1.0) : 2.0 * kPi) : edge(1) - edge(0);
        half_edge_columns = openexr && w > 1;
        double s0[kMaxShOrder + 1], c0[kMaxShOrder + 1];
        for (int m = 1; m <= order; ++m) s0[m] = std::sin(m * edge(0)), c0[m] = std::cos(m * edge(0));
        for (int i = 0; i < w; ++i) {
            const double p1 = edge(i + 1);
            for (int m = 1; m <= order; ++m) {
                const double s1 = std::sin(m * p1), c1 = std::cos(m * p1);
                row_tables->at(i, 2 * m - 1) = (s1 - s0[m]) / m;  // ∫ cos(m p)
                row_tables->at(i, 2 * m) = (c0[m] - c1) / m;      // ∫ sin(m p)
                s0[m] = s1, c0[m] = c1;
            }
        }
    }

    // The theta cell of row j: gltf [pi j / h, pi (j + 1) / h]; openexr centred on pi j / (h - 1),
    // half cells at the poles (the whole sphere for h = 1).
    void rowTheta(int j, double& t0, double& t1) const {
        const int h = env.height;
        if (!openexr) {
            t0 = kPi * j / h, t1 = kPi * (j + 1) / h;
        } else if (h == 1) {
            t0 = 0.0, t1 = kPi;
        } else {
            const double c = kPi * j / (h - 1.0), half = 0.5 * kPi / (h - 1.0);
            t0 = j == 0 ? 0.0 : c - half;
            t1 = j == h - 1 ? kPi : c + half;
        }
    }

    // The row table of row j: R_lm = N_lm ∫ P_l^|m|(cos t) sin t dt over the row's theta cell.
    // N_lm P_l^|m|(cos t) = shBasis evaluated at (sin t, 0, cos t) for m >= 0 (the cos(m phi)
    // factor is 1 at phi = 0), which also carries sqrt(2) K_lm. Rows j and h-1-j are mirror
    // cells under t -> pi - t, where P_l^m(-x) = (-1)^(l+m) P_l^m(x): a lower-half row is the
    // exact mirror of its upper-half partner. Computed per row, when the row is projected (on
    // the projecting thread: nothing to build before the first row, nothing stored).
    void rowIntegrals(int j, double* r) const {
        const int h = env.height, order = opt.order;
        const int ju = std::min(j, h - 1 - j);
        for (int k = 0; k < n; ++k) r[k] = 0.0;
        const auto& gl = gaussLegendre(12);
        double y[shCoeffCount(kMaxShOrder)];
        double t0, t1;
        rowTheta(ju, t0, t1);
        const int pieces = std::max(1, int(std::ceil((t1 - t0) / (kPi / 32.0))));
        for (int p = 0; p < pieces; ++p) {
            const double a = t0 + (t1 - t0) * p / pieces, b = t0 + (t1 - t0) * (p + 1) / pieces;
            const double c = 0.5 * (a + b), half = 0.5 * (b - a);
            for (size_t q = 0; q < gl.x.size(); ++q) {
                const double t = c + half * gl.x[q];
                const double st = std::sin(t), ct = std::cos(t);
                const double wq = half * gl.w[q] * st;
                shBasis(order, glm::dvec3(st, 0.0, ct), y);
                for (int l = 0; l <= order; ++l)
                    for (int m = 0; m <= l; ++m) r[shIndex(l, m)] += wq * y[shIndex(l, m)];
            }
        }
        // m < 0 entries share the m > 0 row integral (sin(|m| phi) in place of cos).
        for (int l = 0; l <= order; ++l)
            for (int m = 1; m <= l; ++m) r[shIndex(l, -m)] = r[shIndex(l, m)];
        if (ju != j)
            for (int l = 0; l <= order; ++l)
                for (int m = -l; m <= l; ++m)
                    if ((l + std::abs(m)) % 2) r[shIndex(l, m)] = -r[shIndex(l, m)];
    }

    void rowContribution(int image, int j, const float* row, glm::dvec3* out, RowStats& st) const {
        const int w = env.width;
        for (int k = 0; k < n; ++k) out[k] = glm::dvec3(0.0);
        if (exact_latlong) {
            // The hot loop (sh_row_kernel.cpp): policy, statistics and the sums of L times the
            // column tables cos/sin(m phi) for m >= 1; t[0] = dphi is the same for every column,
            // so it multiplies the plain row sum.
            detail::RowSums rs;
            detail::latlongRowSums(row, *row_tables, policy, rs);
            if (rs.nonfinite > 0) {
                st.nonfinite = rs.nonfinite;
                st.first_nonfinite_x = rs.first_nonfinite_x;
            }
            st.negative = rs.negative;
            // Solid angle of a full-width cell of the row: dphi (cos t0 - cos t1), written as
            // 2 sin((t0 + t1)/2) sin((t1 - t0)/2) (no cancellation near the poles).
            double omega;
            if (!openexr) {
                omega =
                    (2.0 * kPi / w) * 2.0 * std::sin(kPi * (j + 0.5) / env.height) * std::sin(0.5 * kPi / env.height);
            } else {
                double t0, t1;
                rowTheta(j, t0, t1);
                omega = dphi * 2.0 * std::sin(0.5 * (t0 + t1)) * std::sin(0.5 * (t1 - t0));
            }
            // openexr: the two seam columns are half cells; take half of each back off the sums.
            double edge_sum[3] = {0.0, 0.0, 0.0};
            if (half_edge_columns) {
                bool nf = false;
                for (int c = 0; c < 3; ++c)
                    edge_sum[c] = 0.5 * (double(detail::sanitizeRadiance(row[c], policy, nf)) +
                                         double(detail::sanitizeRadiance(row[3 * (w - 1) + c], policy, nf)));
            }
            for (int c = 0; c < 3; ++c) {
                st.weighted[c] += (rs.s[0][c] - edge_sum[c]) * omega;
                rs.s[0][c] = (rs.s[0][c] - edge_sum[c]) * dphi;
                st.min[c] = std::min(st.min[c], double(rs.min[c]));
                st.max[c] = std::max(st.max[c], double(rs.max[c]));
            }
            st.solid_angle += omega * (half_edge_columns ? w - 1 : w);
            auto A = [&](int k) { return glm::dvec3(rs.s[k][0], rs.s[k][1], rs.s[k][2]); };
            double r[shCoeffCount(kMaxShOrder)];
            rowIntegrals(j, r);
            for (int l = 0; l <= opt.order; ++l) {
                out[shIndex(l, 0)] = r[shIndex(l, 0)] * A(0);
                for (int m = 1; m <= l; ++m) {
                    out[shIndex(l, m)] = r[shIndex(l, m)] * A(2 * m - 1);
                    out[shIndex(l, -m)] = r[shIndex(l, -m)] * A(2 * m);
                }
            }
            return;
        }
        double y[shCoeffCount(kMaxShOrder)];
        for (int i = 0; i < w; ++i) {
            const TexelGeometry g = (*geometry)(image, i, j);
            if (g.solid_angle <= 0.0) continue;
            bool nf = false;
            const glm::dvec3 L(detail::sanitizeRadiance(row[3 * i], policy, nf),
                               detail::sanitizeRadiance(row[3 * i + 1], policy, nf),
                               detail::sanitizeRadiance(row[3 * i + 2], policy, nf));
            accountTexel(st, L, g.solid_angle, nf, i);
            if (opt.order == 2)
                shBasisOrder2(g.dir, y);
            else
                shBasis(opt.order, g.dir, y);
            const glm::dvec3 lw = L * g.solid_angle;
            for (int k = 0; k < n; ++k) out[k] += lw * y[k];
        }
    }

    static void accountTexel(RowStats& st, const glm::dvec3& L, double omega, bool nonfinite, int i) {
        st.min = glm::min(st.min, L);
        st.max = glm::max(st.max, L);
        st.weighted += L * omega;
        st.solid_angle += omega;
        if (nonfinite) {
            if (st.nonfinite == 0) st.first_nonfinite_x = i;
            ++st.nonfinite;
        }
        if (L.x < 0 || L.y < 0 || L.z < 0) ++st.negative;
    }
};

ShProjector::ShProjector(const EnvLayout& env, const ProjectOptions& opt) : m_impl(new Impl) {
    PROBE_ASSERT(opt.order >= 0 && opt.order <= kMaxShOrder, "SH order out of range");
    m_impl->env = env;
    m_impl->opt = opt;
    m_impl->n = shCoeffCount(opt.order);
    m_impl->policy = detail::RowPolicy{opt.nonfinite, opt.clamp_max};
    m_impl->exact_latlong = env.layout == Layout::LatLong;
    m_impl->openexr = env.convention == LatLongConvention::OpenExr;
    if (m_impl->exact_latlong)
        m_impl->buildLatLongTables();
    else
        m_impl->geometry = std::make_unique<TexelGeometryTable>(env);
    m_impl->blocks_per_image = (env.height + kBlockRows - 1) / kBlockRows;
    m_impl->block_acc.assign(size_t(imageCount(env)) * m_impl->blocks_per_image * m_impl->n, glm::dvec3(0.0));
    m_impl->stats.min = glm::dvec3(std::numeric_limits<double>::infinity());
    m_impl->stats.max = glm::dvec3(-std::numeric_limits<double>::infinity());
}

ShProjector::~ShProjector() { delete m_impl; }

void ShProjector::addRows(int image, int y0, int count, const float* rgb) {
    Impl& im = *m_impl;
    const int n = im.n, w = im.env.width;
    std::vector<glm::dvec3> contrib(size_t(count) * n);
    std::vector<RowStats> rs(count);
    parallelFor(im.opt.exec, count, [&](long long r) {
        im.rowContribution(image, y0 + int(r), rgb + size_t(r) * w * 3, &contrib[size_t(r) * n], rs[r]);
    });
    // Sequential, row-ordered merge: deterministic for any thread count and chunking.
    for (int r = 0; r < count; ++r) {
        const int j = y0 + r;
        glm::dvec3* acc = &im.block_acc[(size_t(image) * im.blocks_per_image + j / kBlockRows) * n];
        for (int k = 0; k < n; ++k) acc[k] += contrib[size_t(r) * n + k];
        ProjectionStats& s = im.stats;
        const RowStats& st = rs[r];
        s.min = glm::min(s.min, st.min);
        s.max = glm::max(s.max, st.max);
        s.mean_radiance += st.weighted;  // normalised in finish()
        s.solid_angle += st.solid_angle;
        if (st.nonfinite > 0 && s.nonfinite_pixels == 0) {
            s.first_nonfinite_x = st.first_nonfinite_x;
            s.first_nonfinite_y = j;
            s.first_nonfinite_image = image;
        }
        s.nonfinite_pixels += st.nonfinite;
        s.negative_pixels += st.negative;
    }
}

Result<ShCoeffs> ShProjector::finish(const glm::dmat3& transform) {
    Impl& im = *m_impl;
    ProjectionStats& s = im.stats;
    if (s.solid_angle > 0) s.mean_radiance /= s.solid_angle;
    if (!(s.min.x <= s.max.x)) s.min = s.max = glm::dvec3(0.0);
    if (im.opt.nonfinite == NonfinitePolicy::Error && s.nonfinite_pixels > 0) {
        std::string where =
            "(" + std::to_string(s.first_nonfinite_x) + ", " + std::to_string(s.first_nonfinite_y) + ")";
        if (im.env.layout == Layout::Faces) where += " of face " + std::to_string(s.first_nonfinite_image);
        return makeError(ErrorCode::NonFinite,
                         std::to_string(s.nonfinite_pixels) + " pixel(s) are NaN or infinite, the first at " + where,
                         {}, ErrorHint::NonfiniteZeroOrClamp);
    }
    ShCoeffs c = ShCoeffs::zero(im.opt.order);
    const size_t nblocks = im.block_acc.size() / im.n;
    for (size_t b = 0; b < nblocks; ++b)
        for (int k = 0; k < im.n; ++k) c.rgb[k] += im.block_acc[b * im.n + k];
    glm::dmat3 r = transform;
    if (im.exact_latlong) {
        // Yhat(d) = Y(P d), P = (x, z, y) (P = P^-1): world coefficients = D(T P) Lhat.
        const glm::dmat3 p(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 0));
        r = transform * p;
    }
    return rotateSh(c, r);
}

void ShProjector::setThreads(int threads) { m_impl->opt.exec.threads = threads; }

const ProjectionStats& ShProjector::stats() const { return m_impl->stats; }

Result<ShCoeffs> projectSh(const EnvLayout& env, const float* rgb, const ProjectOptions& opt,
                           const glm::dmat3& transform, ProjectionStats* stats) {
    PROBE_TRY(validateLayout(env));
    ShProjector proj(env, opt);
    const size_t image_floats = size_t(env.width) * env.height * 3;
    for (int im = 0; im < imageCount(env); ++im)
        for (int y = 0; y < env.height; y += 64) {
            const int count = std::min(64, env.height - y);
            proj.addRows(im, y, count, rgb + im * image_floats + size_t(y) * env.width * 3);
        }
    Result<ShCoeffs> r = proj.finish(transform);
    if (stats) *stats = proj.stats();
    return r;
}

}  // namespace probe
