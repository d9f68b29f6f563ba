// SPDX-License-Identifier: Apache-2.0
// GGX-prefiltered radiance cube mip chains (docs/specular.md).
//
// This follows:
//   - B. Walter, S. Marschner, H. Li, K. Torrance, "Microfacet Models for Refraction through
//     Rough Surfaces", EGSR 2007: the GGX distribution D.
//   - B. Karis, "Real Shading in Unreal Engine 4", SIGGRAPH 2013: the split-sum prefiltered
//     radiance with n = v and the (n.l) weight.
//
// Method (docs/specular.md#quadrature):
//   1. Base cube. The source is resampled to a GL cube of face size M >= size (M is raised until
//      the finest texels resolve the sharpest lobe). Every base texel keeps moments, not a
//      colour: its energy sum L Omega (RGB), its solid angle Omega, the brightness-weighted
//      direction sum sum w Omega d (w = max(0, R + G + B)) and the geometric sum sum Omega d. A source
//      finer than the base cube is splatted (each source texel adds its L Omega at its centre:
//      energy is conserved exactly, a one-texel sun stays one sun); a coarser one is gathered
//      (each base texel is cut into s x s parts of exact solid angle, each reading the source
//      texel it falls in).
//   2. Pyramid: each coarser level sums 2 x 2 children, so every node holds exact sums.
//   3. Level 0 = base pyramid level log2(M/size): E / Omega, the box filter.
//   4. Level k >= 1: for each output texel w, a quadtree walk from the six whole faces down:
//      a node of angular radius rho at angle theta from w is used whole when it is finer than
//      `accuracy` times the lobe width, or when rho <= accuracy (theta - rho); nodes wholly
//      below the horizon of w are skipped. A used node adds E K(w.a) to the numerator and
//      Omega K(w.g) to the denominator, a = the node's brightness centroid, g = its geometric
//      centroid: a node holding one bright texel is evaluated exactly where that texel is, and
//      a constant map gives exactly 1 (white furnace) because numerator and denominator then
//      coincide.
#include <probe/specular.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "sh/sh_row_kernel.h"

namespace probe {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxBaseSize = 1024;  // the base cube is not raised above max(size, this)
constexpr int kMaxSize = 16384;
constexpr size_t kStride = 10;                        // E.rgb, Omega, sum w Omega d, sum Omega d
constexpr size_t kMaxSplatBytes = size_t(256) << 20;  // per-block accumulators, all blocks

bool isPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }
int log2i(int n) {
    int l = 0;
    while ((1 << l) < n) ++l;
    return l;
}

// l-space width of the GGX lobe: the angle between w and l where tan(theta_h) = alpha.
double lobeWidth(double alpha) { return 2.0 * std::atan(alpha); }

// Largest angular radius (centroid to corner) of a texel of a cube face of size n: the texel at
// the face centre, widened by 10% because the centroid is not the centre of the bounding circle.
double texelRadius(int n) { return 1.1 * std::atan((2.0 / n) / std::sqrt(2.0)); }

struct Source {
    EnvLayout layout;
    const float* rgb;
    detail::RowPolicy policy;
    glm::dmat3 transform, inverse;
    glm::vec3 value(size_t texel) const {
        bool nf = false;
        const float* p = rgb + texel * 3;
        return {detail::sanitizeRadiance(p[0], policy, nf), detail::sanitizeRadiance(p[1], policy, nf),
                detail::sanitizeRadiance(p[2], policy, nf)};
    }
};

// Adds one sample (radiance L over solid angle omega, direction d) to a base texel's moments.
inline void addSample(float* m, const glm::vec3& L, double omega, const glm::dvec3& d) {
    const double w = std::max(0.0, double(L.x) + L.y + L.z) * omega;
    m[0] += float(L.x * omega);
    m[1] += float(L.y * omega);
    m[2] += float(L.z * omega);
    m[3] += float(omega);
    m[4] += float(w * d.x);
    m[5] += float(w * d.y);
    m[6] += float(w * d.z);
    m[7] += float(omega * d.x);
    m[8] += float(omega * d.y);
    m[9] += float(omega * d.z);
}

size_t baseIndex(int n, int face, int i, int j) { return ((size_t(face) * n + j) * n + i) * kStride; }

// One part of a base texel in the gather: its solid angle, direction and source texel.
struct Part {
    double omega;
    glm::dvec3 d;
    long long texel;  // -1: outside the source
};

// Cuts base texel (face, i, j) into s x s parts of exact solid angle and finds the source texel
// under each part's centre (method step 1).
template <class F>
void forEachPart(const Source& src, int n, int face, int i, int j, int s, F&& f) {
    const int w = src.layout.width, h = src.layout.height;
    for (int b = 0; b < s; ++b) {
        const double t0 = (j + double(b) / s) / n, t1 = (j + double(b + 1) / s) / n;
        for (int a = 0; a < s; ++a) {
            const double s0 = (i + double(a) / s) / n, s1 = (i + double(a + 1) / s) / n;
            Part p{cubeRectSolidAngle(2 * s0 - 1, 2 * s1 - 1, 2 * t0 - 1, 2 * t1 - 1),
                   cubeFaceDirection(face, 0.5 * (s0 + s1), 0.5 * (t0 + t1)), -1};
            int image = 0;
            double x = 0, y = 0;
            if (directionToPixel(src.layout, src.inverse * p.d, image, x, y)) {
                const int ix = std::clamp(int(std::floor(x)), 0, w - 1), iy = std::clamp(int(std::floor(y)), 0, h - 1);
                p.texel = (long long)(size_t(image) * h + iy) * w + ix;
            }
            f(p);
        }
    }
}

// Gathers base texel (face, i, j) from its parts, each part's solid angle scaled by `scale` of
// its source texel (empty: 1).
void gatherTexel(const Source& src, int n, int face, int i, int j, int s, const std::vector<double>& scale, float* m) {
    forEachPart(src, n, face, i, j, s, [&](const Part& p) {
        if (p.texel < 0) return;
        const double k = scale.empty() ? 1.0 : scale[size_t(p.texel)];
        if (k > 0) addSample(m, src.value(size_t(p.texel)), p.omega * k, p.d);
    });
}

// Splats the source rows [r0, r1) (rows of all images concatenated) into `acc`.
void splatRows(const Source& src, const TexelGeometryTable& geo, int n, long long r0, long long r1, float* acc) {
    const EnvLayout& L = src.layout;
    const int w = L.width, h = L.height;
    const bool latlong = L.layout == Layout::LatLong && L.convention == LatLongConvention::Gltf;
    std::vector<double> cos_phi, sin_phi;
    if (latlong) {
        cos_phi.resize(w), sin_phi.resize(w);
        for (int i = 0; i < w; ++i) {
            const double phi = 2.0 * kPi * ((i + 0.5) / w - 0.5);
            cos_phi[i] = std::cos(phi), sin_phi[i] = std::sin(phi);
        }
    }
    for (long long r = r0; r < r1; ++r) {
        const int image = int(r / h), j = int(r % h);
        double st = 0, ct = 0, row_omega = 0;
        if (latlong) {
            const TexelGeometry g0 = texelGeometry(L, 0, 0, j);  // the row's solid angle
            const double theta = kPi * (j + 0.5) / h;
            st = std::sin(theta), ct = std::cos(theta), row_omega = g0.solid_angle;
        }
        for (int i = 0; i < w; ++i) {
            glm::dvec3 d;
            double omega;
            if (latlong) {
                d = glm::dvec3(st * cos_phi[i], ct, st * sin_phi[i]);
                omega = row_omega;
            } else {
                const TexelGeometry g = geo(image, i, j);
                if (!(g.solid_angle > 0)) continue;
                d = g.dir, omega = g.solid_angle;
            }
            d = src.transform * d;
            int face;
            double s, t;
            cubeFaceCoords(d, face, s, t);
            const int fi = std::min(n - 1, int(s * n)), fj = std::min(n - 1, int(t * n));
            addSample(acc + baseIndex(n, face, fi, fj), src.value((size_t(image) * h + j) * w + i), omega, d);
        }
    }
}

// Step 1: the base cube's moments.
std::vector<float> baseCube(const Source& src, int n, const ExecOptions& exec) {
    const EnvLayout& L = src.layout;
    const size_t texels = size_t(6) * n * n;
    const long long src_texels = (long long)imageCount(L) * L.width * L.height;
    std::vector<float> base(texels * kStride, 0.0f);
    if (src_texels >= 4 * (long long)texels) {
        // Splat in a fixed number of row blocks, each into its own accumulator, summed in block
        // order: the same bits for any thread count.
        const size_t block_bytes = texels * kStride * sizeof(float);
        const int blocks = int(std::clamp<size_t>(kMaxSplatBytes / block_bytes, 1, 4));
        const long long rows = (long long)imageCount(L) * L.height;
        std::vector<std::vector<float>> acc(size_t(blocks - 1));
        TexelGeometryTable geo(L);
        parallelFor(exec, blocks, [&](long long b) {
            float* dst =
                b == 0 ? base.data() : (acc[size_t(b - 1)].assign(texels * kStride, 0.0f), acc[size_t(b - 1)].data());
            splatRows(src, geo, n, rows * b / blocks, rows * (b + 1) / blocks, dst);
        });
        for (const auto& a : acc)
            for (size_t k = 0; k < a.size(); ++k) base[k] += a[k];
        // A base texel that no source texel centre fell in (the rim of a mirror ball) reads the
        // source texel under it.
        for (int f = 0; f < 6; ++f)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i)
                    if (!(base[baseIndex(n, f, i, j) + 3] > 0))
                        gatherTexel(src, n, f, i, j, 2, {}, &base[baseIndex(n, f, i, j)]);
        return base;
    }
    // Gather: parts about a sixth of a source texel and of a base texel across, 6..16 per
    // side, so that the parts reading one texel put its energy where the texel is.
    // Each source texel's parts are then scaled so that together they have its exact solid
    // angle: its energy is kept exactly (a one-texel sun keeps its power), whatever the parts.
    const int s = std::clamp(int(std::ceil(6.0 * std::sqrt(double(src_texels) / double(texels)))), 6, 16);
    std::vector<double> assigned(size_t(src_texels), 0.0);
    for (int f = 0; f < 6; ++f)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                forEachPart(src, n, f, i, j, s, [&](const Part& p) {
                    if (p.texel >= 0) assigned[size_t(p.texel)] += p.omega;
                });
    TexelGeometryTable geo(L);
    std::vector<double> scale(size_t(src_texels), 0.0);
    for (long long t = 0; t < src_texels; ++t) {
        const int per = L.width * L.height;
        const int image = int(t / per), j = int((t % per) / L.width), i = int(t % L.width);
        if (assigned[size_t(t)] > 0) scale[size_t(t)] = geo(image, i, j).solid_angle / assigned[size_t(t)];
    }
    parallelFor(exec, 6LL * n, [&](long long fj) {
        const int f = int(fj / n), j = int(fj % n);
        for (int i = 0; i < n; ++i) gatherTexel(src, n, f, i, j, s, scale, &base[baseIndex(n, f, i, j)]);
    });
    return base;
}

// A pyramid node, ready for the quadrature.
struct Node {
    float e[3];   // energy L Omega
    float omega;  // solid angle
    float a[3];   // brightness centroid (unit)
    float g[3];   // geometric centroid (unit)
};

std::vector<Node> toNodes(const std::vector<double>& m, size_t count) {
    std::vector<Node> out(count);
    for (size_t k = 0; k < count; ++k) {
        const double* p = &m[k * kStride];
        Node& nd = out[k];
        for (int c = 0; c < 3; ++c) nd.e[c] = float(p[c]);
        nd.omega = float(p[3]);
        glm::dvec3 g(p[7], p[8], p[9]), a(p[4], p[5], p[6]);
        const double gl = glm::length(g);
        g = gl > 0 ? g / gl : glm::dvec3(0, 0, 1);
        const double al = glm::length(a);
        // No positive brightness, or its centroid lost to cancellation: the geometric centroid.
        a = al > 1e-6 * std::max(0.0, p[0] + p[1] + p[2]) && al > 0 ? a / al : g;
        for (int c = 0; c < 3; ++c) nd.a[c] = float(a[c]), nd.g[c] = float(g[c]);
    }
    return out;
}

// Step 2: mips[m] has face size n >> m, down to 1.
std::vector<std::vector<Node>> pyramid(const std::vector<float>& base, int n) {
    std::vector<std::vector<Node>> mips;
    std::vector<double> cur(base.begin(), base.end());
    for (int size = n;; size /= 2) {
        mips.push_back(toNodes(cur, size_t(6) * size * size));
        if (size == 1) break;
        const int h = size / 2;
        std::vector<double> next(size_t(6) * h * h * kStride, 0.0);
        for (int f = 0; f < 6; ++f)
            for (int j = 0; j < h; ++j)
                for (int i = 0; i < h; ++i) {
                    double* dst = &next[((size_t(f) * h + j) * h + i) * kStride];
                    for (int b = 0; b < 2; ++b)
                        for (int a = 0; a < 2; ++a) {
                            const double* c = &cur[baseIndex(size, f, 2 * i + a, 2 * j + b)];
                            for (size_t q = 0; q < kStride; ++q) dst[q] += c[q];
                        }
                }
        cur.swap(next);
    }
    return mips;
}

// The kernel without its constant factor alpha^2/pi (it cancels in the ratio).
inline double kernel(double c, double a2) {
    if (c <= 0) return 0.0;
    const double x = 0.5 * (1.0 + c);  // cos^2(theta_h)
    const double q = x * (a2 - 1.0) + 1.0;
    return c / (q * q);
}

// Per-level thresholds of the quadtree walk (method step 4), by pyramid level.
struct WalkPlan {
    double a2 = 0;
    std::vector<char> whole;         // finer than accuracy x lobe width: always used whole
    std::vector<double> cos_accept;  // used whole when w.g <= this
    std::vector<double> cos_cull;    // skipped when w.g < this (wholly below the horizon)
    std::vector<double> sin_rho;     // w.g < this: the node may straddle the horizon
    std::vector<char> straddle_ok;   // such a node's kernel mass is negligible: used whole
};

WalkPlan walkPlan(double alpha, int base_n, int mip_count, double accuracy) {
    WalkPlan p;
    p.a2 = alpha * alpha;
    const double width = lobeWidth(alpha);
    for (int m = 0; m < mip_count; ++m) {
        const double rho = texelRadius(base_n >> m);
        p.whole.push_back(rho <= accuracy * width);
        const double accept = rho * (1.0 + 1.0 / accuracy);
        p.cos_accept.push_back(accept >= kPi ? -2.0 : std::cos(accept));
        p.cos_cull.push_back(0.5 * kPi + rho >= kPi ? -2.0 : std::cos(0.5 * kPi + rho));
        // The kernel has a kink at the horizon (w.l = 0), which a node's centroid does not see:
        // nodes across it are refined until they are smaller than 0.3 accuracy radians (the
        // error of the ring of such nodes is of order rho^2 times the kernel's slope there),
        // unless their largest kernel mass is below 1e-7 of the peak's (the kernel is
        // 1/alpha^4 at c = 1 before its constant factor): sharp lobes are not refined.
        p.sin_rho.push_back(std::sin(std::min(0.5 * kPi, rho)));
        const double mass = kernel(std::sin(std::min(0.5 * kPi, 2.0 * rho)), p.a2) * kPi * rho * rho;
        const double peak = kPi * width * width / (p.a2 * p.a2);
        p.straddle_ok.push_back(mass <= 1e-7 * peak || rho <= 0.3 * accuracy);
    }
    return p;
}

glm::vec3 prefiltered(const std::vector<std::vector<Node>>& mips, int base_n, const WalkPlan& plan,
                      const glm::dvec3& w) {
    struct Item {
        int m, f, i, j;
    };
    Item stack[256];
    int top = 0;
    const int root = int(mips.size()) - 1;
    for (int f = 5; f >= 0; --f) stack[top++] = {root, f, 0, 0};
    double num[3] = {0, 0, 0}, den = 0;
    const double wx = w.x, wy = w.y, wz = w.z;
    while (top > 0) {
        const Item it = stack[--top];
        const int size = base_n >> it.m;
        const Node& nd = mips[size_t(it.m)][(size_t(it.f) * size + it.j) * size + it.i];
        if (!(nd.omega > 0)) continue;
        const double cg = wx * nd.g[0] + wy * nd.g[1] + wz * nd.g[2];
        if (cg < plan.cos_cull[size_t(it.m)]) continue;
        const size_t m = size_t(it.m);
        const bool straddles = cg < plan.sin_rho[m] && !plan.straddle_ok[m];
        if (it.m == 0 || (!straddles && (plan.whole[m] || cg <= plan.cos_accept[m]))) {
            const double ca = wx * nd.a[0] + wy * nd.a[1] + wz * nd.a[2];
            const double ka = kernel(ca, plan.a2);
            num[0] += nd.e[0] * ka, num[1] += nd.e[1] * ka, num[2] += nd.e[2] * ka;
            den += nd.omega * kernel(cg, plan.a2);
            continue;
        }
        for (int b = 1; b >= 0; --b)
            for (int a = 1; a >= 0; --a) stack[top++] = {it.m - 1, it.f, 2 * it.i + a, 2 * it.j + b};
    }
    if (!(den > 0)) return glm::vec3(0.0f);
    return glm::vec3(float(num[0] / den), float(num[1] / den), float(num[2] / den));
}

Status checkFinite(const EnvLayout& layout, const float* rgb, const SpecularOptions& opt) {
    if (opt.nonfinite != NonfinitePolicy::Error) return {};
    const size_t count = size_t(imageCount(layout)) * layout.width * layout.height;
    long long bad = 0;
    size_t first = 0;
    for (size_t k = 0; k < count; ++k) {
        const float* p = rgb + 3 * k;
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
            if (bad++ == 0) first = k;
        }
    }
    if (bad == 0) return {};
    const size_t per_image = size_t(layout.width) * layout.height;
    std::string where = "(" + std::to_string((first % per_image) % layout.width) + ", " +
                        std::to_string((first % per_image) / layout.width) + ")";
    if (layout.layout == Layout::Faces) where += " of face " + std::to_string(first / per_image);
    return makeError(ErrorCode::NonFinite, std::to_string(bad) + " pixel(s) are NaN or infinite, the first at " +
                                               where + "; use --nonfinite zero or --nonfinite clamp to accept them");
}

}  // namespace

int defaultSpecularLevels(int size) { return size <= 16 ? 1 : log2i(size) - 4 + 1; }

double levelRoughness(int k, int n) { return n <= 1 ? 0.0 : double(k) / double(n - 1); }

double specularKernel(double c, double alpha) {
    const double a2 = alpha * alpha;
    return a2 / kPi * kernel(c, a2);
}

Status validateSpecularSize(int size, int levels) {
    if (!isPowerOfTwo(size) || size > kMaxSize)
        return makeError(
            ErrorCode::InvalidArgument,
            "size " + std::to_string(size) + " is not a power of two between 1 and " + std::to_string(kMaxSize));
    const int max_levels = log2i(size) + 1;
    if (levels < 0 || levels > max_levels)
        return makeError(ErrorCode::InvalidArgument, std::to_string(levels) + " levels do not fit a " +
                                                         std::to_string(size) + "x" + std::to_string(size) +
                                                         " cube (1.." + std::to_string(max_levels) + ")");
    return {};
}

Result<std::vector<CubeLevel>> prefilterSpecular(const EnvLayout& layout, const float* rgb,
                                                 const SpecularOptions& opt) {
    if (Status st = validateLayout(layout); !st) return makeError(ErrorCode::InvalidArgument, st.error().message);
    if (Status st = validateSpecularSize(opt.size, opt.levels); !st) return st.error();
    if (!(opt.accuracy > 0.0 && opt.accuracy <= 1.0))
        return makeError(ErrorCode::InvalidArgument, "accuracy must be in (0, 1]");
    const int levels = !opt.level_alpha.empty() ? int(opt.level_alpha.size())
                       : opt.levels > 0         ? opt.levels
                                                : defaultSpecularLevels(opt.size);
    std::vector<double> alpha = opt.level_alpha;
    if (alpha.empty())
        for (int k = 0; k < levels; ++k) alpha.push_back(std::pow(levelRoughness(k, levels), 2));
    if (!opt.level_alpha.empty()) {
        if (opt.levels != 0 && opt.levels != levels)
            return makeError(ErrorCode::InvalidArgument, "levels and level_alpha disagree");
        if (Status st = validateSpecularSize(opt.size, levels); !st) return st.error();
        for (double a : alpha)
            if (!(a >= 0.0 && a <= 1e6))
                return makeError(ErrorCode::InvalidArgument, "a level alpha is not in [0, 1e6]");
    }
    if (Status st = checkFinite(layout, rgb, opt); !st) return st.error();

    // Base size: the finest texels resolve the sharpest lobe (smallest alpha > 0) to `accuracy`.
    int base_n = opt.size;
    double sharpest = 0.0;
    for (double a : alpha)
        if (a > 0.0 && (sharpest == 0.0 || a < sharpest)) sharpest = a;
    if (sharpest > 0.0) {
        const double need = opt.accuracy * lobeWidth(sharpest);
        while (base_n < std::max(opt.size, kMaxBaseSize) && texelRadius(base_n) > need) base_n *= 2;
    }
    Source src{layout, rgb, {opt.nonfinite, opt.clamp_max}, opt.transform, glm::inverse(opt.transform)};
    ExecOptions exec = opt.exec;
    exec.progress = nullptr;
    const std::vector<std::vector<Node>> mips = pyramid(baseCube(src, base_n, exec), base_n);

    std::vector<CubeLevel> out(static_cast<size_t>(levels));
    long long total = 0, done = 0;
    for (int k = 0; k < levels; ++k) total += 6LL * (opt.size >> k) * (opt.size >> k);
    for (int k = 0; k < levels; ++k) {
        CubeLevel& lv = out[size_t(k)];
        lv.size = opt.size >> k;
        lv.alpha = alpha[size_t(k)];
        lv.roughness = opt.level_alpha.empty() ? levelRoughness(k, levels) : std::sqrt(lv.alpha);
        lv.rgb.assign(size_t(6) * lv.size * lv.size * 3, 0.0f);
        const int n = lv.size;
        if (lv.alpha == 0.0) {
            const std::vector<Node>& m0 = mips[size_t(log2i(base_n / n))];
            for (size_t t = 0; t < size_t(6) * n * n; ++t)
                for (int c = 0; c < 3; ++c) lv.rgb[3 * t + c] = m0[t].omega > 0 ? m0[t].e[c] / m0[t].omega : 0.0f;
        } else {
            const WalkPlan plan = walkPlan(lv.alpha, base_n, int(mips.size()), opt.accuracy);
            parallelFor(exec, 6LL * n, [&](long long fj) {
                const int f = int(fj / n), j = int(fj % n);
                for (int i = 0; i < n; ++i) {
                    const glm::vec3 p =
                        prefiltered(mips, base_n, plan, cubeFaceDirection(f, (i + 0.5) / n, (j + 0.5) / n));
                    float* dst = lv.face(f) + (size_t(j) * n + i) * 3;
                    dst[0] = p.x, dst[1] = p.y, dst[2] = p.z;
                }
            });
        }
        done += 6LL * n * n;
        if (opt.exec.progress) opt.exec.progress(done, total);
    }
    return out;
}

}  // namespace probe
