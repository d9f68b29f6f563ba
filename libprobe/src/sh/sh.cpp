// SPDX-License-Identifier: Apache-2.0
// Spherical harmonics: basis, irradiance factors, windows, Ramamoorthi-Hanrahan matrices,
// band rotations.
//
// This work follows:
//   R. Ramamoorthi, P. Hanrahan. "An Efficient Representation for Irradiance Environment Maps",
//   SIGGRAPH 2001: A_0 = pi, A_1 = 2pi/3, A_2 = pi/4 and the matrix form E(n) = n^T M n with
//   c1..c5 = 0.429043, 0.511664, 0.743125, 0.886227, 0.247708 — here computed exactly as products
//   of A_l and the basis constants (c1 = A2 k22, c2 = A1 k1 / 2, c3 = 3 A2 k20, c4 = A0 k00,
//   c5 = A2 k20).
//   P.-P. Sloan. "Stupid Spherical Harmonics (SH) Tricks", GDC 2008: windowing against ringing.
//   R. Green. "Spherical Harmonic Lighting: The Gritty Details", 2003: the associated-Legendre
//   recurrence.
#include <probe/sh.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <utility>

#include "core/quadrature_impl.h"

namespace probe {

namespace {

constexpr double kPi = std::numbers::pi;

// K_lm = sqrt((2l+1)/(4 pi) (l-m)!/(l+m)!) for 0 <= m <= l <= kMaxShOrder.
struct KTable {
    double k[kMaxShOrder + 1][kMaxShOrder + 1] = {};
    KTable() {
        for (int l = 0; l <= kMaxShOrder; ++l)
            for (int m = 0; m <= l; ++m) {
                double ratio = 1.0;  // (l-m)!/(l+m)!
                for (int f = l - m + 1; f <= l + m; ++f) ratio /= f;
                k[l][m] = std::sqrt((2.0 * l + 1.0) / (4.0 * kPi) * ratio);
            }
    }
};
const KTable& kTable() {
    static const KTable t;
    return t;
}

// The l <= 2 constants at full precision.
const double kY00 = 0.5 * std::sqrt(1.0 / kPi);    // 0.282095
const double kY1 = std::sqrt(3.0 / (4.0 * kPi));   // 0.488603
const double kY2a = 0.5 * std::sqrt(15.0 / kPi);   // 1.092548 (xy, yz, xz)
const double kY20 = 0.25 * std::sqrt(5.0 / kPi);   // 0.315392 (3z^2 - 1)
const double kY22 = 0.25 * std::sqrt(15.0 / kPi);  // 0.546274 (x^2 - y^2)

double sinc(double x) { return std::abs(x) < 1e-12 ? 1.0 : std::sin(x) / x; }

// Jacobi eigen-decomposition of a symmetric 3x3 matrix: a = Q diag(lambda) Q^T.
void symmetricEigen3(double a[3][3], double lambda[3], double q[3][3]) {
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) q[i][j] = i == j ? 1.0 : 0.0;
    for (int sweep = 0; sweep < 64; ++sweep) {
        double off = std::abs(a[0][1]) + std::abs(a[0][2]) + std::abs(a[1][2]);
        if (off < 1e-300) break;
        for (int p = 0; p < 2; ++p)
            for (int r = p + 1; r < 3; ++r) {
                if (std::abs(a[p][r]) < 1e-300) continue;
                const double theta = (a[r][r] - a[p][p]) / (2.0 * a[p][r]);
                const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
                const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < 3; ++k) {
                    const double akp = a[k][p], akr = a[k][r];
                    a[k][p] = c * akp - s * akr;
                    a[k][r] = s * akp + c * akr;
                }
                for (int k = 0; k < 3; ++k) {
                    const double apk = a[p][k], ark = a[r][k];
                    a[p][k] = c * apk - s * ark;
                    a[r][k] = s * apk + c * ark;
                }
                for (int k = 0; k < 3; ++k) {
                    const double qkp = q[k][p], qkr = q[k][r];
                    q[k][p] = c * qkp - s * qkr;
                    q[k][r] = s * qkp + c * qkr;
                }
            }
    }
    for (int i = 0; i < 3; ++i) lambda[i] = a[i][i];
}

// The 10242 vertices of a 5-times subdivided icosahedron (unit length).
const std::vector<glm::dvec3>& icosphere() {
    static const std::vector<glm::dvec3> verts = [] {
        const double t = (1.0 + std::sqrt(5.0)) / 2.0;
        std::vector<glm::dvec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                                     {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
        for (auto& p : v) p = glm::normalize(p);
        std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                             {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                             {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                             {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
        for (int level = 0; level < 5; ++level) {
            std::map<std::pair<int, int>, int> mid;
            auto midpoint = [&](int a, int b) {
                auto key = std::minmax(a, b);
                auto it = mid.find(key);
                if (it != mid.end()) return it->second;
                v.push_back(glm::normalize(v[a] + v[b]));
                return mid[key] = int(v.size()) - 1;
            };
            std::vector<std::array<int, 3>> nf;
            nf.reserve(f.size() * 4);
            for (auto& tri : f) {
                int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
                nf.push_back({tri[0], a, c});
                nf.push_back({tri[1], b, a});
                nf.push_back({tri[2], c, b});
                nf.push_back({a, b, c});
            }
            f = std::move(nf);
        }
        return v;
    }();
    return verts;
}

}  // namespace

void shBasis(int order, const glm::dvec3& d, double* out) {
    PROBE_DCHECK(order >= 0 && order <= kMaxShOrder, "order out of range");
    const KTable& kt = kTable();
    const double x = d.x, y = d.y, z = d.z;
    // C_m + i S_m = (x + i y)^m = sin^m(theta') e^{i m phi'}; Pbar_l^m = P_l^m / sin^m(theta')
    // (Filament's trick: no trigonometry, exact at the poles).
    double cm = 1.0, sm = 0.0;
    double pmm = 1.0;  // Pbar_m^m = (2m-1)!!
    for (int m = 0; m <= order; ++m) {
        if (m > 0) {
            const double c = cm * x - sm * y, s = cm * y + sm * x;
            cm = c;
            sm = s;
            pmm *= 2.0 * m - 1.0;
        }
        double p_lm2 = 0.0, p_lm1 = pmm;  // Pbar_{l-2}^m, Pbar_{l-1}^m
        for (int l = m; l <= order; ++l) {
            double p;
            if (l == m)
                p = pmm;
            else if (l == m + 1)
                p = z * (2.0 * m + 1.0) * pmm;
            else
                p = ((2.0 * l - 1.0) * z * p_lm1 - (l + m - 1.0) * p_lm2) / (l - m);
            if (l > m) {
                p_lm2 = p_lm1;
                p_lm1 = p;
            }
            if (m == 0) {
                out[shIndex(l, 0)] = kt.k[l][0] * p;
            } else {
                const double n = std::numbers::sqrt2 * kt.k[l][m] * p;
                out[shIndex(l, m)] = n * cm;
                out[shIndex(l, -m)] = n * sm;
            }
        }
    }
}

void shBasisOrder2(const glm::dvec3& d, double out[9]) {
    const double x = d.x, y = d.y, z = d.z;
    out[0] = kY00;
    out[1] = kY1 * y;
    out[2] = kY1 * z;
    out[3] = kY1 * x;
    out[4] = kY2a * x * y;
    out[5] = kY2a * y * z;
    out[6] = kY20 * (3.0 * z * z - 1.0);
    out[7] = kY2a * x * z;
    out[8] = kY22 * (x * x - y * y);
}

glm::dvec3 evalSh(const ShCoeffs& c, const glm::dvec3& d) {
    double y[shCoeffCount(kMaxShOrder)];
    shBasis(c.order, d, y);
    glm::dvec3 s(0.0);
    for (int i = 0; i < shCoeffCount(c.order); ++i) s += c.rgb[i] * y[i];
    return s;
}

double irradianceFactor(int l) {
    if (l == 0) return kPi;
    if (l == 1) return 2.0 * kPi / 3.0;
    if (l % 2 == 1) return 0.0;
    double fact_l = 1.0, fact_half = 1.0;
    for (int k = 2; k <= l; ++k) fact_l *= k;
    for (int k = 2; k <= l / 2; ++k) fact_half *= k;
    const double sign = (l / 2 - 1) % 2 == 0 ? 1.0 : -1.0;
    return 2.0 * kPi * sign / ((l + 2.0) * (l - 1.0)) * fact_l / (std::ldexp(1.0, l) * fact_half * fact_half);
}

ShCoeffs irradianceFromRadiance(const ShCoeffs& radiance) {
    ShCoeffs e = radiance;
    for (int l = 0; l <= e.order; ++l)
        for (int m = -l; m <= l; ++m) e.rgb[shIndex(l, m)] *= irradianceFactor(l);
    return e;
}

std::string_view windowName(Window w) {
    switch (w) {
        case Window::None:
            return "none";
        case Window::Hann:
            return "hann";
        case Window::Lanczos:
            return "lanczos";
        case Window::Sinc4:
            return "sinc4";
        case Window::Auto:
            return "auto";
    }
    return "none";
}

std::optional<Window> parseWindow(std::string_view name) {
    for (Window w : {Window::None, Window::Hann, Window::Lanczos, Window::Sinc4, Window::Auto})
        if (windowName(w) == name) return w;
    return std::nullopt;
}

double windowFactor(Window window, int l, double cutoff) {
    if (window == Window::None) return 1.0;
    if (l >= cutoff) return 0.0;
    const double x = kPi * l / cutoff;
    switch (window) {
        case Window::Hann:
            return 0.5 * (1.0 + std::cos(x));
        case Window::Lanczos:
            return sinc(x);
        case Window::Sinc4:
        case Window::Auto: {
            const double s = sinc(x);
            return s * s * s * s;
        }
        default:
            return 1.0;
    }
}

ShCoeffs applyWindow(const ShCoeffs& c, const WindowChoice& w) {
    ShCoeffs out = c;
    for (int l = 0; l <= c.order; ++l) {
        const double h = windowFactor(w.window, l, w.cutoff);
        for (int m = -l; m <= l; ++m) out.rgb[shIndex(l, m)] *= h;
    }
    return out;
}

std::array<double, 5> rhConstants() {
    const double a0 = irradianceFactor(0), a1 = irradianceFactor(1), a2 = irradianceFactor(2);
    return {a2 * kY22, a1 * kY1 / 2.0, 3.0 * a2 * kY20, a0 * kY00, a2 * kY20};
}

IrradianceMatrices irradianceMatrices(const ShCoeffs& radiance) {
    PROBE_ASSERT(radiance.order >= 0, "bad order");
    const auto c = rhConstants();
    auto L = [&](int i, int ch) { return i < int(radiance.rgb.size()) ? radiance.rgb[i][ch] : 0.0; };
    IrradianceMatrices out;
    for (int ch = 0; ch < 3; ++ch) {
        const double L00 = L(0, ch), L1m1 = L(1, ch), L10 = L(2, ch), L11 = L(3, ch);
        const double L2m2 = L(4, ch), L2m1 = L(5, ch), L20 = L(6, ch), L21 = L(7, ch), L22 = L(8, ch);
        const double rows[4][4] = {
            {c[0] * L22, c[0] * L2m2, c[0] * L21, c[1] * L11},
            {c[0] * L2m2, -c[0] * L22, c[0] * L2m1, c[1] * L1m1},
            {c[0] * L21, c[0] * L2m1, c[2] * L20, c[1] * L10},
            {c[1] * L11, c[1] * L1m1, c[1] * L10, c[3] * L00 - c[4] * L20},
        };
        glm::dmat4 m(0.0);
        for (int r = 0; r < 4; ++r)
            for (int col = 0; col < 4; ++col) m[col][r] = rows[r][col];
        out.m[ch] = m;
    }
    return out;
}

glm::dvec3 evalMatrices(const IrradianceMatrices& m, const glm::dvec3& n) {
    const glm::dvec4 v(n, 1.0);
    glm::dvec3 e;
    for (int ch = 0; ch < 3; ++ch) e[ch] = glm::dot(v, m.m[ch] * v);
    return e;
}

double quadricMinOnSphere(const glm::dmat4& m) { return quadricMinimumOnSphere(m).value; }

SphereExtremum quadricMinimumOnSphere(const glm::dmat4& m) {
    // f(x) = x^T A x + 2 b^T x + c on |x| = 1, solved in the eigenbasis of A (x = Q y).
    double a[3][3], lambda[3], q[3][3];
    for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col) a[r][col] = 0.5 * (m[col][r] + m[r][col]);
    const double b[3] = {0.5 * (m[3][0] + m[0][3]), 0.5 * (m[3][1] + m[1][3]), 0.5 * (m[3][2] + m[2][3])};
    const double c = m[3][3];
    symmetricEigen3(a, lambda, q);
    double beta[3];
    for (int i = 0; i < 3; ++i) beta[i] = q[0][i] * b[0] + q[1][i] * b[1] + q[2][i] * b[2];
    const double lmin = std::min({lambda[0], lambda[1], lambda[2]});
    const double scale = std::max({std::abs(lambda[0]), std::abs(lambda[1]), std::abs(lambda[2]), std::abs(beta[0]),
                                   std::abs(beta[1]), std::abs(beta[2]), 1e-300});
    const double tol = 1e-12 * scale;
    auto fAt = [&](const double y[3]) {
        double f = c;
        for (int i = 0; i < 3; ++i) f += lambda[i] * y[i] * y[i] + 2.0 * beta[i] * y[i];
        glm::dvec3 x(0.0);
        for (int r = 0; r < 3; ++r) x[r] = q[r][0] * y[0] + q[r][1] * y[1] + q[r][2] * y[2];
        return SphereExtremum{f, glm::normalize(x)};
    };
    // Stationary points satisfy (lambda_i - mu) y_i = -beta_i with the global minimum at mu <= lmin.
    bool hard = true;
    double s_other = 0.0;
    for (int i = 0; i < 3; ++i) {
        if (lambda[i] - lmin <= tol) {
            if (std::abs(beta[i]) > tol) hard = false;
        } else {
            s_other += beta[i] * beta[i] / ((lambda[i] - lmin) * (lambda[i] - lmin));
        }
    }
    if (hard && s_other <= 1.0) {
        double y[3];
        int free_axis = -1;
        for (int i = 0; i < 3; ++i) {
            if (lambda[i] - lmin <= tol) {
                y[i] = 0.0;
                free_axis = i;
            } else {
                y[i] = -beta[i] / (lambda[i] - lmin);
            }
        }
        y[free_axis] = std::sqrt(std::max(0.0, 1.0 - s_other));
        return fAt(y);
    }
    // Secular equation g(mu) = sum beta^2/(lambda - mu)^2 = 1 on (lmin - |beta|, lmin).
    const double bnorm = std::sqrt(beta[0] * beta[0] + beta[1] * beta[1] + beta[2] * beta[2]);
    double lo = lmin - bnorm - tol, hi = lmin;
    auto g = [&](double mu) {
        double s = 0.0;
        for (int i = 0; i < 3; ++i) s += beta[i] * beta[i] / ((lambda[i] - mu) * (lambda[i] - mu));
        return s;
    };
    for (int it = 0; it < 300; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        (g(mid) > 1.0 ? hi : lo) = mid;
    }
    const double mu = lo;
    double y[3], norm = 0.0;
    for (int i = 0; i < 3; ++i) {
        y[i] = -beta[i] / (lambda[i] - mu);
        norm += y[i] * y[i];
    }
    norm = std::sqrt(norm);
    for (double& v : y) v /= norm;
    return fAt(y);
}

const std::vector<glm::dvec3>& icosphereDirections() { return icosphere(); }

glm::dvec3 shMinOnIcosphere(const ShCoeffs& irradiance) {
    glm::dvec3 mn(std::numeric_limits<double>::infinity());
    for (const auto& v : icosphere()) mn = glm::min(mn, evalSh(irradiance, v));
    return mn;
}

WindowChoice resolveWindow(const ShCoeffs& radiance, Window requested, std::optional<double> cutoff) {
    const double def = radiance.order + 1.0;
    if (requested != Window::Auto) return {requested, cutoff.value_or(def)};
    const double hi_limit = cutoff.value_or(64.0);
    auto nonNegative = [&](double w) {
        const ShCoeffs win = applyWindow(radiance, {Window::Sinc4, w});
        if (radiance.order <= 2) {
            const IrradianceMatrices m = irradianceMatrices(win);
            for (int ch = 0; ch < 3; ++ch)
                if (quadricMinOnSphere(m.m[ch]) < 0.0) return false;
            return true;
        }
        const glm::dvec3 mn = shMinOnIcosphere(irradianceFromRadiance(win));
        return mn.x >= 0.0 && mn.y >= 0.0 && mn.z >= 0.0;
    };
    double lo = def, hi = std::max(def, hi_limit);
    if (nonNegative(hi)) return {Window::Sinc4, hi};
    if (!nonNegative(lo)) return {Window::Sinc4, lo};
    while (hi - lo > 1e-3) {
        const double mid = 0.5 * (lo + hi);
        (nonNegative(mid) ? lo : hi) = mid;
    }
    return {Window::Sinc4, lo};
}

std::vector<double> shBandRotation(int l, const glm::dmat3& r) {
    const int n = 2 * l + 1;
    std::vector<double> d(size_t(n) * n, 0.0);
    // Product rule exact for spherical polynomials of degree <= 2 kMaxShOrder:
    // Gauss-Legendre in z (9 nodes: degree 17) x uniform phi (18 nodes: trig degree 17).
    const auto& gl = gaussLegendre(kMaxShOrder + 1);
    const int nphi = 2 * kMaxShOrder + 2;
    double yd[shCoeffCount(kMaxShOrder)], yr[shCoeffCount(kMaxShOrder)];
    for (size_t a = 0; a < gl.x.size(); ++a) {
        const double z = gl.x[a], s = std::sqrt(std::max(0.0, 1.0 - z * z));
        for (int b = 0; b < nphi; ++b) {
            const double phi = 2.0 * kPi * (b + 0.5) / nphi;
            const glm::dvec3 dir(s * std::cos(phi), s * std::sin(phi), z);
            const double w = gl.w[a] * 2.0 * kPi / nphi;
            shBasis(l, dir, yd);
            shBasis(l, r * dir, yr);
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) d[size_t(i) * n + j] += w * yr[l * l + i] * yd[l * l + j];
        }
    }
    return d;
}

ShCoeffs rotateSh(const ShCoeffs& c, const glm::dmat3& r) {
    ShCoeffs out = c;
    for (int l = 0; l <= c.order; ++l) {
        const int n = 2 * l + 1;
        const std::vector<double> d = shBandRotation(l, r);
        for (int i = 0; i < n; ++i) {
            glm::dvec3 s(0.0);
            for (int j = 0; j < n; ++j) s += d[size_t(i) * n + j] * c.rgb[l * l + j];
            out.rgb[l * l + i] = s;
        }
    }
    return out;
}

}  // namespace probe
