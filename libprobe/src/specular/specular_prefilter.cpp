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
//      energy is conserved exactly, a one-texel sun stays one sun). A coarser gltf lat-long
//      source is splatted in k x k sub-texels of exact (closed-form) solid angle; other coarser
//      layouts are gathered (each base texel is cut into s x s parts of exact solid angle, each
//      reading the source texel it falls in).
//   2. Pyramid: each coarser level sums 2 x 2 children, so every node holds exact sums.
//   3. Level 0 = base pyramid level log2(M/size): E / Omega, the box filter.
//   4. Level k >= 1, by tiles of 8 x 8 output texels: one quadtree walk per tile from the six
//      whole faces down, with every test made for the worst texel of the tile (angles from the
//      tile's centre widened by the tile's radius): a node of angular radius rho at angle theta
//      is used whole when it is finer than `accuracy` times the lobe width, or when
//      rho <= accuracy (theta - rho); nodes wholly below every texel's horizon are skipped. The
//      nodes used are then evaluated for all texels of the tile at once (vectorised): each adds
//      E K(w.a) to a texel's numerator and Omega K(w.g) to its denominator, a = the node's
//      brightness centroid, g = its geometric centroid: a node holding one bright texel is
//      evaluated exactly where that texel is, and a constant map gives 1 (white furnace)
//      because numerator and denominator then coincide.
#include <probe/specular.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/morton.h"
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

// Splats the source rows [r0, r1) (rows of all images concatenated) into `acc`. A gltf lat-long
// source is cut into k x k sub-texels of exact solid angle (closed form), each splatted at its
// centre; other layouts splat whole texels (k = 1).
void splatRows(const Source& src, const TexelGeometryTable& geo, int n, int k, long long r0, long long r1, float* acc) {
    const EnvLayout& L = src.layout;
    const int w = L.width, h = L.height;
    const bool latlong = L.layout == Layout::LatLong && L.convention == LatLongConvention::Gltf;
    std::vector<double> cos_phi, sin_phi;
    if (latlong) {
        cos_phi.resize(size_t(w) * k), sin_phi.resize(size_t(w) * k);
        for (size_t c = 0; c < cos_phi.size(); ++c) {
            const double phi = 2.0 * kPi * ((double(c) + 0.5) / (double(w) * k) - 0.5);
            cos_phi[c] = std::cos(phi), sin_phi[c] = std::sin(phi);
        }
    } else {
        k = 1;
    }
    for (long long r = r0; r < r1; ++r) {
        const int image = int(r / h), j = int(r % h);
        for (int b = 0; b < k; ++b) {
            double st = 0, ct = 0, omega = 0;
            if (latlong) {
                // Sub-row [t0, t1]: cos t0 - cos t1 = 2 sin((t0 + t1)/2) sin((t1 - t0)/2).
                const double t0 = kPi * (j + double(b) / k) / h, t1 = kPi * (j + double(b + 1) / k) / h;
                const double theta = 0.5 * (t0 + t1);
                st = std::sin(theta), ct = std::cos(theta);
                omega = (2.0 * kPi / (double(w) * k)) * 2.0 * st * std::sin(0.5 * (t1 - t0));
            }
            for (int i = 0; i < w; ++i) {
                const glm::vec3 value = src.value((size_t(image) * h + j) * w + i);
                for (int a = 0; a < k; ++a) {
                    glm::dvec3 d;
                    double om = omega;
                    if (latlong) {
                        const size_t c = size_t(i) * k + a;
                        d = glm::dvec3(st * cos_phi[c], ct, st * sin_phi[c]);
                    } else {
                        const TexelGeometry g = geo(image, i, j);
                        if (!(g.solid_angle > 0)) continue;
                        d = g.dir, om = g.solid_angle;
                    }
                    d = src.transform * d;
                    int face;
                    double s, t;
                    cubeFaceCoords(d, face, s, t);
                    const int fi = std::min(n - 1, int(s * n)), fj = std::min(n - 1, int(t * n));
                    addSample(acc + baseIndex(n, face, fi, fj), value, om, d);
                }
            }
        }
    }
}

// Step 1: the base cube's moments.
std::vector<float> baseCube(const Source& src, int n, const ExecOptions& exec) {
    const EnvLayout& L = src.layout;
    const size_t texels = size_t(6) * n * n;
    const long long src_texels = (long long)imageCount(L) * L.width * L.height;
    std::vector<float> base(texels * kStride, 0.0f);
    // A source with fewer than four texels per base texel is splatted in k x k sub-texels when
    // their geometry has a closed form (gltf lat-long), with about as many parts per base texel
    // as the gather below makes; other layouts are gathered.
    int sub = 1;
    if (src_texels < 4 * (long long)texels && L.layout == Layout::LatLong && L.convention == LatLongConvention::Gltf)
        sub = int(std::ceil(6.0 * std::sqrt(double(texels) / double(src_texels))));
    if (src_texels >= 4 * (long long)texels || sub > 1) {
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
            splatRows(src, geo, n, sub, rows * b / blocks, rows * (b + 1) / blocks, dst);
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

// Position of texel (i, j) of a face in a pyramid level: Morton order, so that the four
// children of a node are adjacent (the walk reads them together).
inline uint32_t morton(int i, int j) { return detail::morton(uint32_t(i), uint32_t(j)); }

// Nodes of one pyramid level of face size `size` from its moments (row order), in Morton order
// per face.
template <class T>
std::vector<Node> toNodes(const T* m, int size) {
    const size_t per_face = size_t(size) * size;
    std::vector<Node> out(6 * per_face);
    for (size_t k = 0; k < out.size(); ++k) {
        const T* p = &m[k * kStride];
        const size_t f = k / per_face, t = k % per_face;
        Node& nd = out[f * per_face + morton(int(t % size), int(t / size))];
        for (int c = 0; c < 3; ++c) nd.e[c] = float(p[c]);
        nd.omega = float(p[3]);
        glm::dvec3 g(p[7], p[8], p[9]), a(p[4], p[5], p[6]);
        const double gl = glm::length(g);
        g = gl > 0 ? g / gl : glm::dvec3(0, 0, 1);
        const double al = glm::length(a);
        // No positive brightness, or its centroid lost to cancellation: the geometric centroid.
        a = al > 1e-6 * std::max(0.0, double(p[0]) + p[1] + p[2]) && al > 0 ? a / al : g;
        for (int c = 0; c < 3; ++c) nd.a[c] = float(a[c]), nd.g[c] = float(g[c]);
    }
    return out;
}

// The moments of the next coarser level (face size / 2), each the sum of 2 x 2 children.
template <class T>
std::vector<double> sumChildren(const T* cur, int size) {
    const int h = size / 2;
    std::vector<double> next(size_t(6) * h * h * kStride, 0.0);
    for (int f = 0; f < 6; ++f)
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < h; ++i) {
                double* dst = &next[((size_t(f) * h + j) * h + i) * kStride];
                for (int b = 0; b < 2; ++b)
                    for (int a = 0; a < 2; ++a) {
                        const T* c = &cur[baseIndex(size, f, 2 * i + a, 2 * j + b)];
                        for (size_t q = 0; q < kStride; ++q) dst[q] += c[q];
                    }
            }
    return next;
}

// Step 2: mips[m] has face size n >> m, down to 1. The base moments are released once the
// first coarser level is summed.
std::vector<std::vector<Node>> pyramid(std::vector<float> base, int n) {
    std::vector<std::vector<Node>> mips;
    mips.push_back(toNodes(base.data(), n));
    if (n == 1) return mips;
    std::vector<double> cur = sumChildren(base.data(), n);
    base = {};
    for (int size = n / 2;; size /= 2) {
        mips.push_back(toNodes(cur.data(), size));
        if (size == 1) break;
        cur = sumChildren(cur.data(), size);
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

// Per-level constants of the quadtree walk (method step 4), by pyramid level.
struct WalkPlan {
    double a2 = 0;
    std::vector<double> rho;        // a node's angular radius
    std::vector<double> accept;     // used whole at angles >= this from the texel
    std::vector<char> whole;        // finer than accuracy x lobe width: always used whole
    std::vector<char> straddle_ok;  // a node across the horizon has negligible kernel mass
};

WalkPlan walkPlan(double alpha, int base_n, int mip_count, double accuracy) {
    WalkPlan p;
    p.a2 = alpha * alpha;
    const double width = lobeWidth(alpha);
    for (int m = 0; m < mip_count; ++m) {
        const double rho = texelRadius(base_n >> m);
        p.rho.push_back(rho);
        p.whole.push_back(rho <= accuracy * width);
        p.accept.push_back(rho * (1.0 + 1.0 / accuracy));
        // The kernel has a kink at the horizon (w.l = 0), which a node's centroid does not see:
        // nodes across it are refined until they are smaller than 0.3 accuracy radians (the
        // error of the ring of such nodes is of order rho^2 times the kernel's slope there),
        // unless their largest kernel mass is below 1e-7 of the peak's (the kernel is
        // 1/alpha^4 at c = 1 before its constant factor): sharp lobes are not refined.
        const double mass = kernel(std::sin(std::min(0.5 * kPi, 2.0 * rho)), p.a2) * kPi * rho * rho;
        const double peak = kPi * width * width / (p.a2 * p.a2);
        p.straddle_ok.push_back(mass <= 1e-7 * peak || rho <= 0.3 * accuracy);
    }
    return p;
}

// The walk's angle tests as cosines of the node's geometric centroid against a tile's centre
// direction, for a tile whose texel centres lie within `radius` of it: a test passes for the
// tile only if it passes for every texel of the tile (angles from a texel differ from angles
// from the centre by at most `radius`).
struct TileTests {
    std::array<double, 16> cos_accept;  // used whole when c.g <= this
    std::array<double, 16> cos_cull;    // skipped when c.g < this (below every texel's horizon)
    std::array<double, 16> sin_rho;     // c.g < this: the node may straddle a texel's horizon
};

double cosOrFloor(double angle) { return angle >= kPi ? -2.0 : std::cos(angle); }

TileTests tileTests(const WalkPlan& plan, double radius) {
    TileTests t{};
    for (size_t m = 0; m < plan.rho.size(); ++m) {
        const double rho = plan.rho[m];
        t.cos_accept[m] = cosOrFloor(plan.accept[m] + radius);
        t.cos_cull[m] = cosOrFloor(0.5 * kPi + rho + radius);
        t.sin_rho[m] = rho + radius >= 0.5 * kPi ? 2.0 : std::sin(rho + radius);
    }
    return t;
}

// The nodes one tile uses, as arrays (the evaluation reads them in order, vectorised).
struct NodeList {
    std::vector<float> ax, ay, az, gx, gy, gz, er, eg, eb, om;
    void clear() {
        for (auto* v : {&ax, &ay, &az, &gx, &gy, &gz, &er, &eg, &eb, &om}) v->clear();
    }
    void push(const Node& n) {
        ax.push_back(n.a[0]), ay.push_back(n.a[1]), az.push_back(n.a[2]);
        gx.push_back(n.g[0]), gy.push_back(n.g[1]), gz.push_back(n.g[2]);
        er.push_back(n.e[0]), eg.push_back(n.e[1]), eb.push_back(n.e[2]), om.push_back(n.omega);
    }
    size_t size() const { return om.size(); }
};

// Step 4's walk for one tile: every node the tile's texels use, in a fixed order.
void collectNodes(const std::vector<std::vector<Node>>& mips, const WalkPlan& plan, const TileTests& t,
                  const glm::dvec3& c, NodeList& list) {
    struct Item {
        int m;
        uint32_t index;  // in mips[m]: face * size^2 + Morton code
    };
    Item stack[256];
    int top = 0;
    const int root = int(mips.size()) - 1;
    for (int f = 5; f >= 0; --f) stack[top++] = {root, uint32_t(f)};
    list.clear();
    while (top > 0) {
        const Item it = stack[--top];
        const Node& nd = mips[size_t(it.m)][it.index];
        if (!(nd.omega > 0)) continue;
        const size_t m = size_t(it.m);
        const double cg = c.x * nd.g[0] + c.y * nd.g[1] + c.z * nd.g[2];
        if (cg < t.cos_cull[m]) continue;
        const bool straddles = cg < t.sin_rho[m] && !plan.straddle_ok[m];
        if (it.m == 0 || (!straddles && (plan.whole[m] || cg <= t.cos_accept[m]))) {
            list.push(nd);
            continue;
        }
        // Children: the face's index scales by 4 (face * size^2 and the Morton code alike).
        for (uint32_t q = 4; q-- > 0;) stack[top++] = {it.m - 1, 4 * it.index + q};
    }
}

constexpr int kLanes = 8;       // texels per evaluation block (one AVX register of float)
constexpr size_t kChunk = 128;  // nodes per float partial sum

// The kernel max(0, c) / q^2 of node direction u (brightness or geometric centroid) for texel
// direction w, in one of two forms (docs/specular.md#quadrature):
//   dot:   c = w.u, q = p + s c;
//   chord: with e = |w - u|^2 (= 2 (1 - c) to within the rounding of |w| and |u| as a factor),
//          c = 1 - e/2, q = p + s e: 1 - c keeps its relative precision near the peak, where
//          the dot form loses it to cancellation (q ~ alpha^2 there).
// Written with the same IEEE operations per lane in both clones (no FMA: ISO C++ keeps
// -ffp-contract=off).
template <class T, bool kChord>
__attribute__((always_inline)) inline void kernelPair(T wx, T wy, T wz, T ux, T uy, T uz, T p, T s, T& k) {
    T c, q;
    if constexpr (kChord) {
        const T dx = wx - ux, dy = wy - uy, dz = wz - uz, e = dx * dx + dy * dy + dz * dz;
        c = T(1) - T(0.5) * e, q = p + s * e;
    } else {
        c = wx * ux + wy * uy + wz * uz, q = p + s * c;
    }
    k = (c > T(0) ? c : T(0)) / (q * q);
}

template <class T, bool kChord>
__attribute__((always_inline)) inline void evaluateLanes(const T* wx, const T* wy, const T* wz, const NodeList& list,
                                                         T p, T s, double* out /* 4 * kLanes */) {
    double sum[4][kLanes] = {};
    T lx[kLanes], ly[kLanes], lz[kLanes];
    for (int k = 0; k < kLanes; ++k) lx[k] = wx[k], ly[k] = wy[k], lz[k] = wz[k];
    const size_t count = list.size();
    for (size_t c0 = 0; c0 < count; c0 += kChunk) {
        const size_t c1 = std::min(count, c0 + kChunk);
        T acc_r[kLanes] = {}, acc_g[kLanes] = {}, acc_b[kLanes] = {}, acc_w[kLanes] = {};
        for (size_t i = c0; i < c1; ++i) {
            const T ax = list.ax[i], ay = list.ay[i], az = list.az[i], gx = list.gx[i], gy = list.gy[i],
                    gz = list.gz[i], er = list.er[i], eg = list.eg[i], eb = list.eb[i], om = list.om[i];
            for (int k = 0; k < kLanes; ++k) {
                T ka, kg;
                kernelPair<T, kChord>(lx[k], ly[k], lz[k], ax, ay, az, p, s, ka);
                kernelPair<T, kChord>(lx[k], ly[k], lz[k], gx, gy, gz, p, s, kg);
                acc_r[k] += er * ka;
                acc_g[k] += eg * ka;
                acc_b[k] += eb * ka;
                acc_w[k] += om * kg;
            }
        }
        for (int k = 0; k < kLanes; ++k)
            sum[0][k] += acc_r[k], sum[1][k] += acc_g[k], sum[2][k] += acc_b[k], sum[3][k] += acc_w[k];
    }
    for (int q = 0; q < 4; ++q)
        for (int k = 0; k < kLanes; ++k) out[q * kLanes + k] = sum[q][k];
}

#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__) && !defined(PROBE_NO_TARGET_CLONES)
#define PROBE_SPECULAR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define PROBE_SPECULAR_CLONES
#endif

PROBE_SPECULAR_CLONES
void evaluateDot(const float* wx, const float* wy, const float* wz, const NodeList& list, float p, float s,
                 double* out) {
    evaluateLanes<float, false>(wx, wy, wz, list, p, s, out);
}

PROBE_SPECULAR_CLONES
void evaluateChord(const float* wx, const float* wy, const float* wz, const NodeList& list, float p, float s,
                   double* out) {
    evaluateLanes<float, true>(wx, wy, wz, list, p, s, out);
}

PROBE_SPECULAR_CLONES
void evaluateChordDouble(const double* wx, const double* wy, const double* wz, const NodeList& list, double p, double s,
                         double* out) {
    evaluateLanes<double, true>(wx, wy, wz, list, p, s, out);
}

constexpr int kTile = 8;  // output texels per tile side
// Forms of the kernel by alpha^2 (kernelPair): the float dot form from kDotMinA2 (its rounding
// near the peak, 6e-8 / alpha^2 relative, is then below 1e-4), the float chord form down to
// kFloatMinA2 (q^2 >= alpha^4 stays a normal float), double below.
constexpr double kDotMinA2 = 1e-3;
constexpr double kFloatMinA2 = 1e-12;

// Angle between unit vectors, accurate near 0.
double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// Step 4 for one level: tiles of kTile x kTile texels, each walked once and evaluated for all
// of its texels (docs/specular.md#quadrature).
void prefilterLevel(const std::vector<std::vector<Node>>& mips, const WalkPlan& plan, CubeLevel& lv,
                    const ExecOptions& exec) {
    const int n = lv.size, tile = std::min(n, kTile), side = n / tile;
    const int texels = tile * tile, padded = (texels + kLanes - 1) / kLanes * kLanes;
    // q = x (a^2 - 1) + 1 with x = (1 + c) / 2 = 1 - e/4, divided by a^2 when a^2 > 1 (a common
    // factor of numerator and denominator) so that it stays within [min(a^2, 1/2), 1].
    const bool dot = plan.a2 >= kDotMinA2, single = plan.a2 >= kFloatMinA2;
    double p = dot ? 0.5 * (1.0 + plan.a2) : plan.a2, s = dot ? 0.5 * (plan.a2 - 1.0) : 0.25 * (1.0 - plan.a2);
    if (plan.a2 > 1.0) p /= plan.a2, s /= plan.a2;
    parallelFor(exec, 6LL * side * side, [&](long long t) {
        const int f = int(t / (side * side)), ty = int(t / side % side), tx = int(t % side);
        const glm::dvec3 c = glm::normalize(cubeFaceDirection(f, (tx + 0.5) / side, (ty + 0.5) / side));
        std::vector<double> wx(size_t(padded), c.x), wy(size_t(padded), c.y), wz(size_t(padded), c.z);
        double radius = 0;
        for (int k = 0; k < texels; ++k) {
            const int i = tx * tile + k % tile, j = ty * tile + k / tile;
            const glm::dvec3 d = cubeFaceDirection(f, (i + 0.5) / n, (j + 0.5) / n);
            wx[size_t(k)] = d.x, wy[size_t(k)] = d.y, wz[size_t(k)] = d.z;
            radius = std::max(radius, angleBetween(c, d));
        }
        NodeList list;
        collectNodes(mips, plan, tileTests(plan, radius * (1.0 + 1e-9) + 1e-12), c, list);
        double out[4 * kLanes];
        for (int k0 = 0; k0 < texels; k0 += kLanes) {
            if (single) {
                float fx[kLanes], fy[kLanes], fz[kLanes];
                for (int k = 0; k < kLanes; ++k)
                    fx[k] = float(wx[size_t(k0 + k)]), fy[k] = float(wy[size_t(k0 + k)]),
                    fz[k] = float(wz[size_t(k0 + k)]);
                (dot ? evaluateDot : evaluateChord)(fx, fy, fz, list, float(p), float(s), out);
            } else {
                evaluateChordDouble(&wx[size_t(k0)], &wy[size_t(k0)], &wz[size_t(k0)], list, p, s, out);
            }
            for (int k = 0; k < kLanes && k0 + k < texels; ++k) {
                const int i = tx * tile + (k0 + k) % tile, j = ty * tile + (k0 + k) / tile;
                float* dst = lv.face(f) + (size_t(j) * n + i) * 3;
                const double den = out[3 * kLanes + k];
                for (int q = 0; q < 3; ++q) dst[q] = den > 0 ? float(out[q * kLanes + k] / den) : 0.0f;
            }
        }
    });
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
            const size_t per_face = size_t(n) * n;
            for (size_t t = 0; t < 6 * per_face; ++t) {
                const Node& nd = m0[t / per_face * per_face + morton(int(t % n), int(t % per_face / n))];
                for (int c = 0; c < 3; ++c) lv.rgb[3 * t + c] = nd.omega > 0 ? nd.e[c] / nd.omega : 0.0f;
            }
        } else {
            const WalkPlan plan = walkPlan(lv.alpha, base_n, int(mips.size()), opt.accuracy);
            prefilterLevel(mips, plan, lv, exec);
        }
        done += 6LL * n * n;
        if (opt.exec.progress) opt.exec.progress(done, total);
    }
    return out;
}

}  // namespace probe
