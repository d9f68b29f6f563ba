// SPDX-License-Identifier: Apache-2.0
// Irradiance maps: SH evaluation (Ramamoorthi & Hanrahan 2001, "An Efficient Representation for
// Irradiance Environment Maps") and the exact cosine convolution used as ground truth.
//
// The exact method sums w_i max(0, n.a_i) over every cosine sample. exactIrradiance() does it over
// a hierarchy of sample blocks (docs/irradiance.md#exact-method): per block, the vector sum
// S = sum w_i a_i (per channel) and a cone that contains every sample direction; a block whose cone
// lies entirely above n's horizon contributes n.S, one entirely below contributes nothing, and only
// blocks the horizon crosses are opened, down to their samples. Groups of four neighbouring
// normals are walked together, one SIMD lane each; a lane's terms and their order are those of a
// walk for its normal alone. Everything runs in double; each group is reduced by one thread, so the
// result does not depend on the thread count.
//
// exactIrradianceFullSum() is the dense reference: every (normal, sample) pair, vectorised across
// 16 normals (no reassociation needed, so no -ffast-math), float partial sums over chunks of kChunk
// samples added to double accumulators in sample order.
#include <probe/irradiance.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <numbers>
#include <string>

#include "core/morton.h"
#include "sh/irradiance_rows.h"

namespace probe {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kLanes = 16;                    // normals per kernel block (two AVX registers of float)
constexpr int kChunk = 128;                   // samples per float partial sum
constexpr int kBlocksPerProgressStep = 32;    // full sum: blocks of kLanes normals per thread and step
constexpr int kNormalsPerProgressStep = 256;  // tree: normals per thread and step
constexpr int kRowsBatch = 1024;              // lat-long rows: normals that share a pass over the rows
// Outputs of at most this many normals take the rows, denser ones the tree, whose groups then
// share most of their blocks (the measured crossover: docs/irradiance.md#lat-long-rows).
constexpr int kRowsMaxNormals = 32768;

double luminance(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

using detail::finite3;

// Geometry of every texel of a layout: the mean direction (unnormalised moment / Omega) for gltf
// lat-long, else the centre direction, and the solid angle.
struct TexelSet {
    std::vector<glm::dvec3> dir;
    std::vector<double> omega;
};

TexelSet inputTexels(const EnvLayout& env, const glm::dmat3& transform) {
    TexelSet t;
    const int images = imageCount(env);
    const size_t per = size_t(env.width) * size_t(env.height);
    t.dir.resize(per * images);
    t.omega.resize(per * images);
    if (env.layout == Layout::LatLong && env.convention == LatLongConvention::Gltf) {
        const detail::LatLongMoments m = detail::latLongMoments(env.width, env.height);
        for (int j = 0; j < env.height; ++j)
            for (int i = 0; i < env.width; ++i) {
                size_t k = size_t(j) * env.width + i;
                double omega = m.row_omega[j] * m.dphi;
                glm::dvec3 c(m.row_s2[j] * m.col_x[i], m.row_y[j] * m.dphi, m.row_s2[j] * m.col_z[i]);
                t.omega[k] = omega;
                t.dir[k] = transform * (c / omega);
            }
        return t;
    }
    for (int im = 0; im < images; ++im)
        for (int j = 0; j < env.height; ++j)
            for (int i = 0; i < env.width; ++i) {
                size_t k = im * per + size_t(j) * env.width + i;
                TexelGeometry g = texelGeometry(env, im, i, j);
                t.omega[k] = g.solid_angle;
                t.dir[k] = transform * g.dir;
            }
    return t;
}

void pushSample(CosineSamples& s, const glm::dvec3& a, const glm::dvec3& w) {
    s.ax.push_back(float(a.x));
    s.ay.push_back(float(a.y));
    s.az.push_back(float(a.z));
    s.wr.push_back(float(w.x));
    s.wg.push_back(float(w.y));
    s.wb.push_back(float(w.z));
}

// The kernel: 16 normals against every sample. Compiled twice on x86-64 (AVX2 and baseline SSE2)
// and chosen at load time; both clones do the same IEEE operations per lane (no FMA: AVX2 alone
// does not enable it, and ISO C++ mode keeps -ffp-contract=off), so results are identical.
#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__) && !defined(PROBE_NO_TARGET_CLONES)
__attribute__((target_clones("avx2", "default")))
#endif
void kernelBlock(const float* __restrict nx, const float* __restrict ny, const float* __restrict nz,
                 const float* __restrict ax, const float* __restrict ay, const float* __restrict az,
                 const float* __restrict wr, const float* __restrict wg, const float* __restrict wb,
                 size_t count, double* __restrict out /* 3 * kLanes */) {
    double sum_r[kLanes] = {}, sum_g[kLanes] = {}, sum_b[kLanes] = {};
    float lx[kLanes], ly[kLanes], lz[kLanes];
    for (int k = 0; k < kLanes; ++k) {
        lx[k] = nx[k];
        ly[k] = ny[k];
        lz[k] = nz[k];
    }
    for (size_t c0 = 0; c0 < count; c0 += kChunk) {
        const size_t c1 = std::min(count, c0 + size_t(kChunk));
        float acc_r[kLanes] = {}, acc_g[kLanes] = {}, acc_b[kLanes] = {};
        for (size_t i = c0; i < c1; ++i) {
            const float x = ax[i], y = ay[i], z = az[i], r = wr[i], g = wg[i], b = wb[i];
            for (int k = 0; k < kLanes; ++k) {
                float d = lx[k] * x + ly[k] * y + lz[k] * z;
                d = d > 0.0f ? d : 0.0f;
                acc_r[k] += d * r;
                acc_g[k] += d * g;
                acc_b[k] += d * b;
            }
        }
        for (int k = 0; k < kLanes; ++k) {
            sum_r[k] += acc_r[k];
            sum_g[k] += acc_g[k];
            sum_b[k] += acc_b[k];
        }
    }
    for (int k = 0; k < kLanes; ++k) {
        out[k] = sum_r[k];
        out[kLanes + k] = sum_g[k];
        out[2 * kLanes + k] = sum_b[k];
    }
}

// ---------------------------------------------------------------------------------------------
// The horizon tree of the exact method (docs/irradiance.md#exact-method)

constexpr uint32_t kLeafSamples = 64;  // a block of at most this many samples is a leaf
// Cones are widened by this angle (radians) over the computed angular extent of their samples: it
// covers the rounding of every angle and dot product the test involves (~1e-15) many times over.
constexpr double kConeMargin = 1e-9;

// A block: a cell of the quadtree over the six faces of directionKey (an aligned range of keys),
// with its cone and its sum, together in two cache lines (the walk reads both).
//
// The cone contains the directions a_i / |a_i| of every sample of the block: unit axis c and
// s = sin(a) for a = alpha + margin, alpha the largest angle between c and a sample direction.
// Every direction u of the cone has angle(n, u) <= angle(n, c) + alpha, so for a unit normal n,
// n.c >= s puts the whole block strictly above n's horizon (n.a_i > 0 for all i) and n.c <= -s
// strictly below; when a >= pi/2, s = 2 and neither test can pass. A block without directions has
// c = 0, s = 0 and S = 0: the test says "above", and it adds nothing.
struct alignas(64) Node {
    double cx = 0.0, cy = 0.0, cz = 0.0, s = 0.0;
    std::array<double, 9> sum{};  // S = sum_i w_i a_i: r (x, y, z), g (x, y, z), b (x, y, z)
    uint32_t first = 0;           // first child (internal) or first sample (leaf)
    uint32_t count = 0;           // children (internal, consecutive) or samples (leaf)
    bool leaf = true;
};

struct HorizonTree {
    std::vector<float> ax, ay, az, wr, wg, wb;  // the samples in key order
    std::vector<Node> nodes;                    // nodes[0] is the root; children follow their parents
};

// A spatial key of a direction: its cube face (major axis) and the Morton code of its 12-bit face
// coordinates. An aligned range of 4^m keys is a square cell of a face.
constexpr uint32_t kFaceKeys = 1u << 24;
uint32_t directionKey(double x, double y, double z) {
    const double ax = std::abs(x), ay = std::abs(y), az = std::abs(z);
    uint32_t face;
    double u, v, m;
    if (ax >= ay && ax >= az) {
        face = x >= 0.0 ? 0 : 1, u = y, v = z, m = ax;
    } else if (ay >= az) {
        face = y >= 0.0 ? 2 : 3, u = x, v = z, m = ay;
    } else {
        face = z >= 0.0 ? 4 : 5, u = x, v = y, m = az;
    }
    if (!(m > 0.0)) return 0;
    auto q = [m](double t) { return uint32_t(std::clamp(int((t / m + 1.0) * 2048.0), 0, 4095)); };
    return face * kFaceKeys + detail::morton(q(u), q(v));  // q(.) < 2^12
}

// Runs f(c, lo, hi) over kSortChunks fixed ranges of [0, n) in parallel (the ranges do not
// depend on the thread count).
constexpr int kSortChunks = 64;
void forChunks(const ExecOptions& exec, size_t n, const std::function<void(int, size_t, size_t)>& f) {
    parallelFor(exec, kSortChunks,
                [&](long long c) { f(int(c), n * size_t(c) / kSortChunks, n * size_t(c + 1) / kSortChunks); });
}

// key << 32 | index of every sample, sorted: a parallel LSD radix sort on the 27 key bits, stable
// within and across the fixed chunks (the entries are distinct, so the order is unique anyway).
std::vector<uint64_t> spatialOrder(const CosineSamples& s, const ExecOptions& exec) {
    const size_t n = s.size();
    std::vector<uint64_t> a(n), b(n);
    forChunks(exec, n, [&](int, size_t lo, size_t hi) {
        for (size_t k = lo; k < hi; ++k) a[k] = uint64_t(directionKey(s.ax[k], s.ay[k], s.az[k])) << 32 | k;
    });
    constexpr int kDigits = 512;
    std::vector<size_t> count(size_t(kSortChunks) * kDigits);
    for (int shift = 32; shift < 59; shift += 9) {
        std::fill(count.begin(), count.end(), 0);
        forChunks(exec, n, [&](int c, size_t lo, size_t hi) {
            size_t* h = &count[size_t(c) * kDigits];
            for (size_t k = lo; k < hi; ++k) ++h[(a[k] >> shift) & (kDigits - 1)];
        });
        size_t at = 0;  // start of each (digit, chunk) run: digits in order, chunks in order within one
        for (int d = 0; d < kDigits; ++d)
            for (int c = 0; c < kSortChunks; ++c) {
                const size_t m = count[size_t(c) * kDigits + d];
                count[size_t(c) * kDigits + d] = at;
                at += m;
            }
        forChunks(exec, n, [&](int c, size_t lo, size_t hi) {
            size_t* h = &count[size_t(c) * kDigits];
            for (size_t k = lo; k < hi; ++k) b[h[(a[k] >> shift) & (kDigits - 1)]++] = a[k];
        });
        a.swap(b);
    }
    return a;
}

// Angle between unit vectors, accurate near 0 (acos is not).
double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// Extent of a block: its axis (normalised sum of sample directions) and raw angular radius.
struct Extent {
    glm::dvec3 dir_sum{0.0};
    glm::dvec3 axis{0.0};
    double alpha = -1.0;  // < 0: no sample direction in the block
};

void setCone(Node& nd, const Extent& x) {
    if (x.alpha < 0.0) return;
    nd.cx = x.axis.x, nd.cy = x.axis.y, nd.cz = x.axis.z;
    const double a = x.alpha + kConeMargin;
    nd.s = a < 0.5 * kPi ? std::sin(a) : 2.0;
}

glm::dvec3 axisOf(const glm::dvec3& sum) {
    const double len = glm::length(sum);
    return len > 0.0 ? sum / len : glm::dvec3(0.0, 0.0, 1.0);
}

// A leaf: exact extent over its samples, and the sums of w a in double.
void buildLeaf(const HorizonTree& t, Node& nd, Extent& x) {
    for (uint32_t i = nd.first; i < nd.first + nd.count; ++i) {
        const glm::dvec3 a(t.ax[i], t.ay[i], t.az[i]);
        const double w[3] = {t.wr[i], t.wg[i], t.wb[i]};
        for (int c = 0; c < 3; ++c)
            for (int d = 0; d < 3; ++d) nd.sum[3 * c + d] += w[c] * a[d];
        if (glm::length(a) > 0.0) x.dir_sum += glm::normalize(a);
    }
    x.axis = axisOf(x.dir_sum);
    for (uint32_t i = nd.first; i < nd.first + nd.count; ++i) {
        const glm::dvec3 a(t.ax[i], t.ay[i], t.az[i]);
        if (glm::length(a) > 0.0) x.alpha = std::max(x.alpha, angleBetween(x.axis, glm::normalize(a)));
    }
}

// An internal block from its children: the union of their sums, an axis from their direction
// sums, and the radius bound max(angle(axis, child axis) + child radius) (triangle inequality).
void buildInternal(std::vector<Node>& nodes, std::vector<Extent>& ext, size_t k) {
    Node& nd = nodes[k];
    Extent& x = ext[k];
    for (uint32_t c = nd.first; c < nd.first + nd.count; ++c) {
        x.dir_sum += ext[c].dir_sum;
        for (int d = 0; d < 9; ++d) nd.sum[d] += nodes[c].sum[d];
    }
    x.axis = axisOf(x.dir_sum);
    for (uint32_t c = nd.first; c < nd.first + nd.count; ++c)
        if (ext[c].alpha >= 0.0) x.alpha = std::max(x.alpha, angleBetween(x.axis, ext[c].axis) + ext[c].alpha);
}

// The quadtree's shape: the root's children are the six faces, every other block's the four
// quarters of its key range that hold samples; a block of at most kLeafSamples samples (or of a
// single key) is a leaf. Children are appended in order, so they follow their parent.
void buildShape(HorizonTree& t, const std::vector<uint32_t>& keys) {
    struct Range {
        uint64_t lo, size;
    };
    std::vector<Range> ranges{{0, 6ull * kFaceKeys}};
    t.nodes.assign(1, Node{});
    t.nodes[0].count = uint32_t(keys.size());
    for (size_t k = 0; k < t.nodes.size(); ++k) {
        const Range r = ranges[k];
        const uint32_t i0 = t.nodes[k].first, i1 = i0 + t.nodes[k].count;
        if (i1 - i0 <= kLeafSamples || r.size == 1) continue;
        const int parts = k == 0 ? 6 : 4;
        const uint64_t part = r.size / parts;
        const uint32_t first = uint32_t(t.nodes.size());
        uint32_t b = i0;
        for (int q = 0; q < parts; ++q) {
            const uint64_t hi = r.lo + part * (q + 1);
            const uint32_t e = uint32_t(std::lower_bound(keys.begin() + b, keys.begin() + i1, hi) - keys.begin());
            if (e > b) {
                t.nodes.emplace_back();
                t.nodes.back().first = b;
                t.nodes.back().count = e - b;
                ranges.push_back({r.lo + part * q, part});
            }
            b = e;
        }
        t.nodes[k].leaf = false;
        t.nodes[k].first = first;
        t.nodes[k].count = uint32_t(t.nodes.size()) - first;
    }
}

// The tree of a sample set. The samples are gathered into key order from `s`; when `owned`
// (then &s == owned) each source array is released as soon as it is gathered.
HorizonTree buildHorizonTree(const CosineSamples& s, CosineSamples* owned, const ExecOptions& exec) {
    HorizonTree t;
    std::vector<uint32_t> keys(s.size());
    {
        const std::vector<uint64_t> order = spatialOrder(s, exec);
        forChunks(exec, order.size(), [&](int, size_t lo, size_t hi) {
            for (size_t k = lo; k < hi; ++k) keys[k] = uint32_t(order[k] >> 32);
        });
        std::vector<float> CosineSamples::*const src[6] = {&CosineSamples::ax, &CosineSamples::ay, &CosineSamples::az,
                                                           &CosineSamples::wr, &CosineSamples::wg, &CosineSamples::wb};
        std::vector<float>* dst[6] = {&t.ax, &t.ay, &t.az, &t.wr, &t.wg, &t.wb};
        for (int a = 0; a < 6; ++a) {
            const std::vector<float>& from = s.*src[a];
            std::vector<float>& to = *dst[a];
            to.resize(from.size());
            forChunks(exec, order.size(), [&](int, size_t lo, size_t hi) {
                for (size_t k = lo; k < hi; ++k) to[k] = from[uint32_t(order[k])];
            });
            if (owned) std::vector<float>().swap(owned->*src[a]);
        }
    }
    buildShape(t, keys);
    std::vector<uint32_t>().swap(keys);
    std::vector<Extent> ext(t.nodes.size());
    std::vector<uint32_t> leaves;
    for (size_t k = 0; k < t.nodes.size(); ++k)
        if (t.nodes[k].leaf) leaves.push_back(uint32_t(k));
    parallelFor(exec, (long long)leaves.size(), [&](long long q) {
        const uint32_t k = leaves[q];
        buildLeaf(t, t.nodes[k], ext[k]);
    });
    for (size_t k = t.nodes.size(); k-- > 0;)
        if (!t.nodes[k].leaf) buildInternal(t.nodes, ext, k);
    for (size_t k = 0; k < t.nodes.size(); ++k) setCone(t.nodes[k], ext[k]);
    return t;
}

// The walk of a group of kGroup normals (docs/irradiance.md#exact-method), lane g for normal g,
// in double vectors of kGroup lanes (GCC/Clang vector extensions: the AVX2 clone runs them as
// 256-bit operations, the baseline one as 128-bit; the same IEEE operations per lane, no FMA).
constexpr int kGroup = 4;
typedef double GroupD __attribute__((vector_size(8 * kGroup)));
typedef long long GroupL __attribute__((vector_size(8 * kGroup)));

struct NormalGroup {
    double nx[kGroup], ny[kGroup], nz[kGroup];  // the normals (the sums use them as given)
    double ux[kGroup], uy[kGroup], uz[kGroup];  // unit normals (the block tests)
    long long live[kGroup];                     // -1: a normal of non-zero length, 0: no normal
};

// E of the group's normals by one depth-first walk from the root. Every lane carries its own
// state: a block is decided per lane (above: the lane adds n.S; below: nothing) and opened for
// the lanes it decides for neither; a leaf is summed densely (every sample against every lane,
// two interleaved partial sums in sample order) and added to the lanes still open. A lane thus
// receives exactly the terms, in exactly the order, of a walk for its normal alone: its result
// does not depend on the other normals of the group.
#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__) && !defined(PROBE_NO_TARGET_CLONES)
__attribute__((target_clones("avx2", "default")))
#endif
void groupIrradiance(const HorizonTree& t, const NormalGroup& g, double* __restrict out /* 3 * kGroup */) {
    GroupD nx, ny, nz, ux, uy, uz;
    GroupL live;
    std::memcpy(&nx, g.nx, sizeof nx), std::memcpy(&ny, g.ny, sizeof ny), std::memcpy(&nz, g.nz, sizeof nz);
    std::memcpy(&ux, g.ux, sizeof ux), std::memcpy(&uy, g.uy, sizeof uy), std::memcpy(&uz, g.uz, sizeof uz);
    std::memcpy(&live, g.live, sizeof live);
    GroupD er = {}, eg = {}, eb = {};
    struct Entry {
        uint32_t next, end;  // children still to visit
        GroupL open;         // lanes that visit them
    };
    Entry stack[16];  // one entry per level (depth <= 14)
    int sp = 0;
    stack[sp++] = Entry{0, 1, live};
    while (sp > 0) {
        Entry& top = stack[sp - 1];
        if (top.next == top.end) {
            --sp;
            continue;
        }
        const GroupL lanes = top.open;
        const Node& nd = t.nodes[top.next++];
        const GroupD d = ux * nd.cx + uy * nd.cy + uz * nd.cz;
        const GroupL above = (d >= nd.s) & lanes;
        const GroupL open = lanes & ~above & ~(d <= -nd.s);
        long long any_open = 0;
        for (int q = 0; q < kGroup; ++q) any_open |= open[q];
        // n.S for the lanes above, +0 for the others (no branch: it would be unpredictable)
        const std::array<double, 9>& v = nd.sum;
        er += (GroupD)((GroupL)(nx * v[0] + ny * v[1] + nz * v[2]) & above);
        eg += (GroupD)((GroupL)(nx * v[3] + ny * v[4] + nz * v[5]) & above);
        eb += (GroupD)((GroupL)(nx * v[6] + ny * v[7] + nz * v[8]) & above);
        if (!any_open) continue;
        if (!nd.leaf) {
            stack[sp++] = Entry{nd.first, nd.first + nd.count, open};
            continue;
        }
        GroupD r0 = {}, g0 = {}, b0 = {}, r1 = {}, g1 = {}, b1 = {};
        const uint32_t end = nd.first + nd.count;
        uint32_t i = nd.first;
        for (; i + 2 <= end; i += 2) {
            GroupD d0 = nx * double(t.ax[i]) + ny * double(t.ay[i]) + nz * double(t.az[i]);
            GroupD d1 = nx * double(t.ax[i + 1]) + ny * double(t.ay[i + 1]) + nz * double(t.az[i + 1]);
            d0 = (GroupD)((GroupL)d0 & (d0 > 0.0));
            d1 = (GroupD)((GroupL)d1 & (d1 > 0.0));
            r0 += d0 * double(t.wr[i]), g0 += d0 * double(t.wg[i]), b0 += d0 * double(t.wb[i]);
            r1 += d1 * double(t.wr[i + 1]), g1 += d1 * double(t.wg[i + 1]), b1 += d1 * double(t.wb[i + 1]);
        }
        if (i < end) {
            GroupD d0 = nx * double(t.ax[i]) + ny * double(t.ay[i]) + nz * double(t.az[i]);
            d0 = (GroupD)((GroupL)d0 & (d0 > 0.0));
            r0 += d0 * double(t.wr[i]), g0 += d0 * double(t.wg[i]), b0 += d0 * double(t.wb[i]);
        }
        er += (GroupD)((GroupL)(r0 + r1) & open);
        eg += (GroupD)((GroupL)(g0 + g1) & open);
        eb += (GroupD)((GroupL)(b0 + b1) & open);
    }
    std::memcpy(out, &er, sizeof er), std::memcpy(out + kGroup, &eg, sizeof eg);
    std::memcpy(out + 2 * kGroup, &eb, sizeof eb);
}

// Runs f(k) for k in [0, items) in batches of at most per_batch items per thread, small enough
// for about kProgressSteps batches, reporting progress (done / total normals, `lanes` normals an
// item) from the calling thread between batches: a bar on a terminal then moves in small steps
// (docs/cli.md#progress). Without a callback, one batch. The items are independent: the
// batching does not change the result.
void forEachInBatches(const ExecOptions& exec, long long items, long long per_batch, size_t normals, int lanes,
                      const std::function<void(long long)>& f) {
    if (!exec.progress) {
        parallelFor(exec, items, f);
        return;
    }
    constexpr long long kProgressSteps = 256;
    const long long threads = resolvedThreads(exec);
    const long long per_thread = std::clamp(items / (threads * kProgressSteps), 1LL, per_batch);
    const long long batch = std::max<long long>(1, threads * per_thread);
    for (long long b0 = 0; b0 < items; b0 += batch) {
        const long long nb = std::min(batch, items - b0);
        parallelFor(exec, nb, [&](long long b) { f(b0 + b); });
        if (exec.progress)
            exec.progress(std::min<long long>((long long)normals, (b0 + nb) * lanes), (long long)normals);
    }
}

// E for every normal, in groups of kGroup normals whose horizons lie close together, so that
// their walks open mostly the same blocks: n and -n share their horizon, so the normals are
// ordered by the spatial key (directionKey) of whichever of n, -n has a positive major axis, then
// by that sign, and cut into groups of consecutive ones (two neighbours and their antipodes, where
// the output has antipodal texels). One group a task.
std::vector<glm::dvec3> treeIrradianceAll(const HorizonTree& t, const std::vector<glm::dvec3>& normals,
                                          const ExecOptions& exec) {
    std::vector<uint64_t> order(normals.size());
    for (size_t k = 0; k < normals.size(); ++k) {
        const glm::dvec3& n = normals[k];
        const uint32_t key = directionKey(n.x, n.y, n.z), face = key / kFaceKeys, flip = face % 2;
        const uint32_t canon = flip ? directionKey(-n.x, -n.y, -n.z) : key;
        order[k] = uint64_t(canon << 1 | flip) << 32 | k;
    }
    std::sort(order.begin(), order.end());
    std::vector<glm::dvec3> result(normals.size());
    const long long groups = (long long)((normals.size() + kGroup - 1) / kGroup);
    forEachInBatches(exec, groups, kNormalsPerProgressStep / kGroup, normals.size(), kGroup, [&](long long q) {
        NormalGroup g{};
        const size_t base = size_t(q) * kGroup;
        const int lanes = int(std::min<size_t>(kGroup, normals.size() - base));
        for (int l = 0; l < lanes; ++l) {
            const glm::dvec3& n = normals[uint32_t(order[base + l])];
            const double len = glm::length(n);
            if (!(len > 0.0)) continue;
            g.nx[l] = n.x, g.ny[l] = n.y, g.nz[l] = n.z;
            g.ux[l] = n.x / len, g.uy[l] = n.y / len, g.uz[l] = n.z / len;
            g.live[l] = -1;
        }
        double e[3 * kGroup];
        groupIrradiance(t, g, e);
        for (int l = 0; l < lanes; ++l)
            result[uint32_t(order[base + l])] = glm::dvec3(e[l], e[kGroup + l], e[2 * kGroup + l]);
    });
    return result;
}

Status checkCoeffs(const ShCoeffs& c) {
    if (c.order < 0 || c.order > kMaxShOrder)
        return makeError(ErrorCode::InvalidArgument,
                         "SH order " + std::to_string(c.order) + " outside 0.." + std::to_string(kMaxShOrder));
    if (c.rgb.size() != size_t(shCoeffCount(c.order)))
        return makeError(ErrorCode::InvalidArgument, "expected " + std::to_string(shCoeffCount(c.order)) +
                                                         " SH coefficients for order " + std::to_string(c.order) +
                                                         ", got " + std::to_string(c.rgb.size()));
    for (size_t i = 0; i < c.rgb.size(); ++i)
        for (int ch = 0; ch < 3; ++ch)
            if (!std::isfinite(c.rgb[i][ch]))
                return makeError(ErrorCode::NonFinite,
                                 "SH coefficient " + std::to_string(i) + " is not finite (NaN or Inf)");
    return {};
}

}  // namespace

std::string_view normalizationName(IrradianceNormalization n) { return n == IrradianceNormalization::E ? "E" : "E/pi"; }

std::optional<IrradianceNormalization> parseNormalization(std::string_view name) {
    if (name == "E") return IrradianceNormalization::E;
    if (name == "E/pi") return IrradianceNormalization::EOverPi;
    return std::nullopt;
}

void layoutDirections(const EnvLayout& layout, std::vector<glm::dvec3>& dirs, std::vector<double>& solid_angles) {
    const int images = imageCount(layout);
    const size_t per = size_t(layout.width) * size_t(layout.height);
    dirs.resize(per * images);
    solid_angles.resize(per * images);
    for (int im = 0; im < images; ++im)
        for (int j = 0; j < layout.height; ++j)
            for (int i = 0; i < layout.width; ++i) {
                size_t k = im * per + size_t(j) * layout.width + i;
                TexelGeometry g = texelGeometry(layout, im, i, j);
                dirs[k] = g.dir;
                solid_angles[k] = g.solid_angle;
            }
}

// ---------------------------------------------------------------------------------------------
// SH method

glm::dvec3 shIrradiance(const ShCoeffs& radiance, const glm::dvec3& n) {
    return evalSh(irradianceFromRadiance(radiance), n);
}

Result<IrradianceMap> shIrradianceMap(const ShCoeffs& radiance, const EnvLayout& out, IrradianceNormalization norm,
                                      const ExecOptions& exec) {
    if (Status st = validateLayout(out); !st)
        return makeError(ErrorCode::InvalidArgument, "output layout: " + st.error().message);
    if (Status st = checkCoeffs(radiance); !st) return st.error();
    const ShCoeffs e = irradianceFromRadiance(radiance);
    const double scale = norm == IrradianceNormalization::EOverPi ? 1.0 / kPi : 1.0;
    IrradianceMap map;
    map.layout = out;
    const int images = imageCount(out);
    const size_t per = size_t(out.width) * size_t(out.height);
    map.rgb.assign(per * images * 3, 0.0f);
    parallelFor(exec, (long long)images * out.height, [&](long long row) {
        const int im = int(row / out.height), j = int(row % out.height);
        for (int i = 0; i < out.width; ++i) {
            TexelGeometry g = texelGeometry(out, im, i, j);
            if (!(g.solid_angle > 0.0)) continue;
            glm::dvec3 v = evalSh(e, g.dir) * scale;
            float* p = &map.rgb[(im * per + size_t(j) * out.width + i) * 3];
            p[0] = float(v.x);
            p[1] = float(v.y);
            p[2] = float(v.z);
        }
    });
    return map;
}

// ---------------------------------------------------------------------------------------------
// Exact method

namespace {

// The exact method's input checks: layout, prefilter factor, non-finite texels (counted, the
// first position reported: docs/conventions.md#input-errors-exit-codes-and-limits).
Status checkExactInput(const EnvLayout& in, const float* rgb, const ExactOptions& opt) {
    if (Status st = validateLayout(in); !st)
        return makeError(ErrorCode::InvalidArgument, "input layout: " + st.error().message);
    if (opt.prefilter < 1)
        return makeError(ErrorCode::InvalidArgument, "prefilter factor must be >= 1 (1 = full resolution)");
    const int images = imageCount(in);
    const size_t per = size_t(in.width) * size_t(in.height);
    const size_t total = per * images;
    long long nonfinite = 0;
    size_t first_bad = 0;
    for (size_t k = 0; k < total; ++k)
        if (!finite3(rgb + 3 * k)) {
            if (nonfinite++ == 0) first_bad = k;
        }
    if (nonfinite > 0 && opt.nonfinite == NonfinitePolicy::Error) {
        const size_t im = first_bad / per, rem = first_bad % per;
        std::string where = "(";  // built step by step: GCC 12 -Wrestrict false positive on "(" + string
        where += std::to_string(rem % in.width);
        where += ", ";
        where += std::to_string(rem / in.width);
        where += ")";
        if (images > 1) where += " of face " + std::to_string(im);
        return makeError(ErrorCode::NonFinite,
                         std::to_string(nonfinite) + " non-finite (NaN/Inf) pixels, first at " + where, {},
                         ErrorHint::NonfiniteZero);
    }
    return {};
}

// cosineSamples() after checkExactInput().
CosineSamples checkedCosineSamples(const EnvLayout& in, const float* rgb, const ExactOptions& opt) {
    const int images = imageCount(in);
    const size_t per = size_t(in.width) * size_t(in.height);
    const size_t total = per * images;
    auto texel = [&](size_t k) -> glm::dvec3 {
        const float* p = rgb + 3 * k;
        if (!finite3(p)) return glm::dvec3(0.0);
        return glm::dvec3(p[0], p[1], p[2]);
    };

    const TexelSet geo = inputTexels(in, opt.transform);
    CosineSamples s;
    // energy with Neumaier-compensated summation (millions of terms; a plain double sum drifts ~1e-11)
    glm::dvec3 comp(0.0);
    for (size_t k = 0; k < total; ++k) {
        if (!(geo.omega[k] > 0.0)) continue;
        ++s.input_texels;
        const glm::dvec3 v = texel(k) * geo.omega[k];
        for (int c = 0; c < 3; ++c) {
            const double t = s.energy[c] + v[c];
            comp[c] += std::abs(s.energy[c]) >= std::abs(v[c]) ? (s.energy[c] - t) + v[c] : (v[c] - t) + s.energy[c];
            s.energy[c] = t;
        }
    }
    s.energy += comp;

    if (opt.prefilter == 1) {
        s.ax.reserve(s.input_texels);
        s.ay.reserve(s.input_texels);
        s.az.reserve(s.input_texels);
        s.wr.reserve(s.input_texels);
        s.wg.reserve(s.input_texels);
        s.wb.reserve(s.input_texels);
        for (size_t k = 0; k < total; ++k)
            if (geo.omega[k] > 0.0) pushSample(s, geo.dir[k], texel(k) * geo.omega[k]);
        return s;
    }

    // prefilter: mean luminance (solid-angle weighted) sets the "bright" threshold
    double sum_y = 0.0, sum_omega = 0.0;
    for (size_t k = 0; k < total; ++k)
        if (geo.omega[k] > 0.0) {
            glm::dvec3 l = texel(k);
            sum_y += luminance(l.x, l.y, l.z) * geo.omega[k];
            sum_omega += geo.omega[k];
        }
    const double mean_y = sum_omega > 0.0 ? sum_y / sum_omega : 0.0;
    const double threshold = mean_y > 0.0 ? opt.bright_factor * mean_y : INFINITY;
    const int n = opt.prefilter;
    for (int im = 0; im < images; ++im)
        for (int bj = 0; bj < in.height; bj += n)
            for (int bi = 0; bi < in.width; bi += n) {
                glm::dvec3 w(0.0), v(0.0), g(0.0);
                double sy = 0.0, so = 0.0;
                bool negative = false;
                for (int j = bj; j < std::min(in.height, bj + n); ++j)
                    for (int i = bi; i < std::min(in.width, bi + n); ++i) {
                        const size_t k = im * per + size_t(j) * in.width + i;
                        const double om = geo.omega[k];
                        if (!(om > 0.0)) continue;
                        const glm::dvec3 l = texel(k);
                        const double y = luminance(l.x, l.y, l.z);
                        if (y > threshold) {  // keep bright texels (the sun) at full resolution
                            pushSample(s, geo.dir[k], l * om);
                            ++s.bright_texels;
                            continue;
                        }
                        w += l * om;
                        v += (y * om) * geo.dir[k];
                        g += om * geo.dir[k];
                        sy += y * om;
                        so += om;
                        negative = negative || y < 0.0;
                    }
                if (!(so > 0.0)) continue;
                // luminance-weighted mean direction: exact for the block's luminance wherever the
                // whole block is above the horizon; the geometric mean when luminance is not positive
                const glm::dvec3 a = (sy > 0.0 && !negative) ? v / sy : g / so;
                pushSample(s, a, w);
            }
    return s;
}

}  // namespace

Result<CosineSamples> cosineSamples(const EnvLayout& in, const float* rgb, const ExactOptions& opt) {
    if (Status st = checkExactInput(in, rgb, opt); !st) return st.error();
    return checkedCosineSamples(in, rgb, opt);
}

std::vector<glm::dvec3> exactIrradiance(const CosineSamples& samples, const std::vector<glm::dvec3>& normals,
                                        const ExecOptions& exec) {
    return treeIrradianceAll(buildHorizonTree(samples, nullptr, exec), normals, exec);
}

std::vector<glm::dvec3> exactIrradianceFullSum(const CosineSamples& samples, const std::vector<glm::dvec3>& normals,
                                               const ExecOptions& exec) {
    const size_t count = normals.size();
    std::vector<glm::dvec3> result(count, glm::dvec3(0.0));
    const long long blocks = (long long)((count + kLanes - 1) / kLanes);
    auto run_block = [&](long long b) {
        float nx[kLanes] = {}, ny[kLanes] = {}, nz[kLanes] = {};
        const size_t base = size_t(b) * kLanes;
        const int lanes = int(std::min<size_t>(kLanes, count - base));
        for (int k = 0; k < lanes; ++k) {
            nx[k] = float(normals[base + k].x);
            ny[k] = float(normals[base + k].y);
            nz[k] = float(normals[base + k].z);
        }
        double out[3 * kLanes];
        kernelBlock(nx, ny, nz, samples.ax.data(), samples.ay.data(), samples.az.data(), samples.wr.data(),
                    samples.wg.data(), samples.wb.data(), samples.size(), out);
        for (int k = 0; k < lanes; ++k) result[base + k] = glm::dvec3(out[k], out[kLanes + k], out[2 * kLanes + k]);
    };
    forEachInBatches(exec, blocks, kBlocksPerProgressStep, count, kLanes, run_block);
    return result;
}

Result<IrradianceMap> exactIrradianceMap(const EnvLayout& in, const float* rgb, const EnvLayout& out,
                                         IrradianceNormalization norm, const ExactOptions& opt,
                                         const ExecOptions& exec) {
    if (Status st = validateLayout(out); !st)
        return makeError(ErrorCode::InvalidArgument, "output layout: " + st.error().message);
    if (Status st = checkExactInput(in, rgb, opt); !st) return st.error();
    std::vector<glm::dvec3> dirs;
    std::vector<double> omega;
    layoutDirections(out, dirs, omega);
    std::vector<glm::dvec3> normals;
    std::vector<size_t> where;
    normals.reserve(dirs.size());
    where.reserve(dirs.size());
    for (size_t k = 0; k < dirs.size(); ++k)
        if (omega[k] > 0.0) {
            normals.push_back(dirs[k]);
            where.push_back(k);
        }
    std::vector<glm::dvec3> e;
    if (normals.size() <= size_t(kRowsMaxNormals) && detail::LatLongRows::applies(in, opt)) {
        // A gltf lat-long input at full resolution into a sparse output: by rows
        // (docs/irradiance.md#lat-long-rows).
        const detail::LatLongRows rows(in, rgb, opt);
        e.resize(normals.size());
        const long long batches = ((long long)normals.size() + kRowsBatch - 1) / kRowsBatch;
        forEachInBatches(exec, batches, 1, normals.size(), kRowsBatch, [&](long long b) {
            const size_t k0 = size_t(b) * kRowsBatch, k1 = std::min(normals.size(), k0 + kRowsBatch);
            rows.irradiance(&normals[k0], k1 - k0, &e[k0]);
        });
    } else {
        CosineSamples samples = checkedCosineSamples(in, rgb, opt);
        const HorizonTree tree = buildHorizonTree(samples, &samples, exec);
        e = treeIrradianceAll(tree, normals, exec);
    }
    const double scale = norm == IrradianceNormalization::EOverPi ? 1.0 / kPi : 1.0;
    IrradianceMap map;
    map.layout = out;
    map.rgb.assign(dirs.size() * 3, 0.0f);
    for (size_t q = 0; q < where.size(); ++q)
        for (int c = 0; c < 3; ++c) map.rgb[where[q] * 3 + c] = float(e[q][c] * scale);
    return map;
}

long long exactIrradianceBytes(const EnvLayout& in, const EnvLayout& out, int prefilter) {
    const double texels = double(in.width) * in.height * imageCount(in);
    const double normals = double(out.width) * out.height * imageCount(out);
    const double p = std::max(1, prefilter);
    const double bytes = texels * (12.0 + 32.0 + 24.0 / (p * p)) + normals * 100.0;
    return bytes >= 9.0e18 ? (long long)9.0e18 : (long long)bytes;
}

// ---------------------------------------------------------------------------------------------
// Comparison

Result<IrradianceComparison> compareIrradiance(const IrradianceMap& a, const IrradianceMap& reference) {
    const EnvLayout& la = a.layout;
    const EnvLayout& lb = reference.layout;
    if (Status st = validateLayout(lb); !st) return makeError(ErrorCode::InvalidArgument, st.error().message);
    if (la.layout != lb.layout || la.width != lb.width || la.height != lb.height ||
        (la.layout == Layout::LatLong && la.convention != lb.convention))
        return makeError(ErrorCode::InvalidArgument,
                         "the two maps differ in layout or size (" + std::string(layoutName(la.layout)) + " " +
                             std::to_string(la.width) + "x" + std::to_string(la.height) + " vs " +
                             std::string(layoutName(lb.layout)) + " " + std::to_string(lb.width) + "x" +
                             std::to_string(lb.height) + ")");
    if (a.rgb.size() != reference.rgb.size())
        return makeError(ErrorCode::InvalidArgument, "the two maps hold different numbers of pixels");
    std::vector<glm::dvec3> dirs;
    std::vector<double> omega;
    layoutDirections(lb, dirs, omega);
    if (a.rgb.size() != omega.size() * 3)
        return makeError(ErrorCode::InvalidArgument, "pixel count does not match the layout");

    auto value = [](const IrradianceMap& m, size_t k, int c) -> double {
        const float* p = &m.rgb[k * 3];
        return c < 3 ? double(p[c]) : luminance(p[0], p[1], p[2]);
    };
    ErrorStats st[4];
    for (int c = 0; c < 4; ++c) {
        double sum_omega = 0.0, sum_abs = 0.0, max_abs_b = 0.0;
        for (size_t k = 0; k < omega.size(); ++k) {
            if (!(omega[k] > 0.0)) continue;
            const double b = value(reference, k, c);
            sum_omega += omega[k];
            sum_abs += omega[k] * std::abs(b);
            max_abs_b = std::max(max_abs_b, std::abs(b));
        }
        const double eps = sum_omega > 0.0 ? 1e-3 * sum_abs / sum_omega : 0.0;
        double sum_rel = 0.0, max_rel = 0.0, sum_d2 = 0.0, sum_b2 = 0.0, max_d = 0.0;
        for (size_t k = 0; k < omega.size(); ++k) {
            if (!(omega[k] > 0.0)) continue;
            const double av = value(a, k, c), b = value(reference, k, c);
            const double d = std::abs(av - b);
            const double den = std::max(std::abs(b), eps);
            const double rel = den > 0.0 ? d / den : (d > 0.0 ? INFINITY : 0.0);
            sum_rel += omega[k] * rel;
            max_rel = std::max(max_rel, rel);
            sum_d2 += omega[k] * d * d;
            sum_b2 += omega[k] * b * b;
            max_d = std::max(max_d, d);
        }
        st[c].mean_rel = sum_omega > 0.0 ? sum_rel / sum_omega : 0.0;
        st[c].max_rel = max_rel;
        st[c].rel_l2 = sum_b2 > 0.0 ? std::sqrt(sum_d2 / sum_b2) : (sum_d2 > 0.0 ? INFINITY : 0.0);
        st[c].max_rel_to_max = max_abs_b > 0.0 ? max_d / max_abs_b : (max_d > 0.0 ? INFINITY : 0.0);
    }
    return IrradianceComparison{st[0], st[1], st[2], st[3]};
}

}  // namespace probe
