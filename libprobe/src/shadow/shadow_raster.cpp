// SPDX-License-Identifier: Apache-2.0
// Deterministic multithreaded CPU depth rasteriser (see shadow_raster.h for the conventions).
//
// Pipeline (docs/shadowbake.md#rasterisation): (1) triangle setup in parallel chunks:
// clip-space transform in double, clipping against the near plane (Sutherland–Hodgman on the
// polygon, clip-space linear), facing and culling, projection to EXR image space; triangles
// whose box holds few texel centres are tested exactly there and dropped when they cover none,
// else become fragments (covered texels with their depth) or keep a mask of covered centres;
// each chunk stores its triangles and fragments grouped by band of kBandRows rows (counting
// sort in triangle order); (2) one task per band: the fragments are written, then the band's
// triangles gathered from the chunks in chunk order; for each row the covered span is solved
// from the three edge equations, then every texel centre in it is tested exactly with
// canonically ordered edge functions and the top-left rule (Pineda 1988; the D3D10 fill
// convention), and depth is the plane value at the centre.
#include <probe/shadow_raster.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <utility>

namespace probe {
namespace {

constexpr int kBandRows = 16;
constexpr std::size_t kSetupChunk = 8192;

struct SetupTri {
    glm::dvec2 v[3];  // image space (x right, y down), in texels
    double attr[3];   // ortho: −z_view; perspective: 1/w
    std::uint32_t tri;
    std::int32_t bary;   // index into the chunk's barycentric table (alpha-masked only), else −1
    int y0, y1, x0, x1;  // inclusive texel bounding box (clamped)
    float zmin;          // float(lower bound of the stored depth): coarse rejection key
    std::uint32_t mask;  // small triangles: the covered centres of the box (coverSmall()), else 0
};

struct ClipVert {
    glm::dvec4 c;
    glm::dvec3 b;  // barycentric coordinates in the source triangle
};

// Edge function of edge (a, b) at p, evaluated with the lexicographically smaller endpoint
// first so that the two triangles sharing an edge get exactly opposite values.
inline double edgeFn(const glm::dvec2& a, const glm::dvec2& b, double px, double py) {
    bool swap = (b.x < a.x) || (b.x == a.x && b.y < a.y);
    const glm::dvec2& s = swap ? b : a;
    const glm::dvec2& e = swap ? a : b;
    double v = (e.x - s.x) * (py - s.y) - (e.y - s.y) * (px - s.x);
    return swap ? -v : v;
}

// edgeFn() split into a per-row and a per-texel part with the same operations (and hence the
// same rounding): v = dx·(py − s.y) − dy·(px − s.x), negated when the endpoints were swapped.
struct CanonEdge {
    double sx, sy, dx, dy, sign;
    CanonEdge(const glm::dvec2& a, const glm::dvec2& b) {
        bool swap = (b.x < a.x) || (b.x == a.x && b.y < a.y);
        const glm::dvec2& s = swap ? b : a;
        const glm::dvec2& e = swap ? a : b;
        sx = s.x;
        sy = s.y;
        dx = e.x - s.x;
        dy = e.y - s.y;
        sign = swap ? -1.0 : 1.0;
    }
    double rowTerm(double py) const { return dx * (py - sy); }
    double at(double row_term, double px) const { return sign * (row_term - dy * (px - sx)); }
};

// Per-edge data for the span bounds of a row.
struct SpanEdge {
    double x0, y0, dx, dy, inv_dy;
    SpanEdge(const glm::dvec2& a, const glm::dvec2& b)
        : x0(a.x), y0(a.y), dx(b.x - a.x), dy(b.y - a.y), inv_dy(dy != 0.0 ? 1.0 / (b.y - a.y) : 0.0) {}
};

inline bool topLeft(const glm::dvec2& a, const glm::dvec2& b) {
    double dx = b.x - a.x, dy = b.y - a.y;
    return (dy == 0.0 && dx > 0.0) || dy < 0.0;
}

inline bool inside(double e, bool tl) { return e > 0.0 || (e == 0.0 && tl); }

// The exact coverage test of an oriented triangle (a, b, c): the same operations in setup and
// in the band, so both decide every centre alike.
struct Coverage {
    bool tl0, tl1, tl2;
    CanonEdge c0, c1, c2;

    Coverage(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c)
        : tl0(topLeft(b, c)), tl1(topLeft(c, a)), tl2(topLeft(a, b)), c0(b, c), c1(c, a), c2(a, b) {}

    // Edge values at the centre (px, py) of a row whose terms are r0..r2; true when covered.
    bool covers(double r0, double r1, double r2, double px, double& e0, double& e1, double& e2) const {
        e0 = c0.at(r0, px);
        e1 = c1.at(r1, px);
        e2 = c2.at(r2, px);
        return inside(e0, tl0) && inside(e1, tl1) && inside(e2, tl2);
    }
};

// Set-up triangles of one chunk, grouped by band: band b's are tris[band_start[b], band_start[b+1])
// (a triangle over several bands is stored in each), in triangle order within a band.
// One covered texel of a small triangle, its depth computed in setup: column i and row j − row0
// of its band packed as i·16 + (j − row0).
struct Fragment {
    std::uint32_t at;
    float z;
};
static_assert(kBandRows == 16, "Fragment packs the row in 4 bits");

struct Chunk {
    std::unique_ptr<SetupTri[]> tris;  // not value-initialised: every element is written
    std::vector<std::uint32_t> band_start;
    std::unique_ptr<Fragment[]> frags;  // grouped by band like tris
    std::vector<std::uint32_t> frag_start;
    std::vector<std::array<glm::dvec3, 3>> bary;
    long long drawn = 0;  // triangles set up (each counted once)
};

}  // namespace

void texelRay(const RasterView& view, double i, double j, glm::dvec3& origin, glm::dvec3& direction) {
    double x = 2.0 * (i + 0.5) / view.width - 1.0;
    double y = view.row_zero_ndc_y * (1.0 - 2.0 * (j + 0.5) / view.height);
    glm::dmat4 inv = glm::inverse(view.projection * view.view);
    auto unproject = [&](double z) {
        glm::dvec4 p = inv * glm::dvec4(x, y, z, 1.0);
        return glm::dvec3(p) / p.w;
    };
    bool perspective = view.projection[3][3] == 0.0;
    glm::dvec3 n = unproject(-1.0), f = unproject(1.0);
    if (perspective) {
        glm::dvec4 eye = glm::inverse(view.view) * glm::dvec4(0, 0, 0, 1);
        origin = glm::dvec3(eye);
        direction = glm::normalize(n - origin);
    } else {
        origin = n;
        direction = glm::normalize(f - n);
    }
}

namespace {

// What every step needs to know about the view.
struct RasterContext {
    const Scene& scene;
    int W, H;
    glm::dmat4 M;  // projection · view
    bool perspective;
    double sy;      // row_zero_ndc_y
    glm::dvec4 vz;  // the view's z row
    CullMode cull;
    double p00, p11, p20, p21;  // projection terms of the radial depth
    bool radial;

    RasterContext(const Scene& s, const RasterView& rv)
        : scene(s),
          W(rv.width),
          H(rv.height),
          M(rv.projection * rv.view),
          perspective(rv.projection[3][3] == 0.0),
          sy(rv.row_zero_ndc_y),
          vz(rv.view[0][2], rv.view[1][2], rv.view[2][2], rv.view[3][2]),
          cull(rv.cull),
          p00(rv.projection[0][0]),
          p11(rv.projection[1][1]),
          p20(rv.projection[2][0]),
          p21(rv.projection[2][1]),
          radial(rv.depth == DepthKind::Radial) {}
};

// Step 1a: clip-space corners, clipped against the near plane (keep z + w >= 0,
// Sutherland–Hodgman). Returns the polygon's corner count (0, 3 or 4).
int clipNear(const RasterContext& ctx, const SceneTriangle& st, ClipVert (&poly)[4], bool& unclipped) {
    ClipVert in[3];
    for (int k = 0; k < 3; ++k) {
        in[k].c = ctx.M * glm::dvec4(st.p[k], 1.0);
        in[k].b = glm::dvec3(k == 0, k == 1, k == 2);
    }
    int np = 0;
    double d[3];
    for (int k = 0; k < 3; ++k) d[k] = in[k].c.z + in[k].c.w;
    unclipped = d[0] >= 0 && d[1] >= 0 && d[2] >= 0;
    if (unclipped) {
        poly[0] = in[0];
        poly[1] = in[1];
        poly[2] = in[2];
        return 3;
    }
    for (int k = 0; k < 3; ++k) {
        const ClipVert& a = in[k];
        const ClipVert& b = in[(k + 1) % 3];
        const double da = d[k], db = d[(k + 1) % 3];
        if (da >= 0) poly[np++] = a;
        if ((da >= 0) != (db >= 0)) {
            const double s = da / (da - db);
            poly[np++] = ClipVert{a.c + s * (b.c - a.c), a.b + s * (b.b - a.b)};
        }
    }
    return np;
}

// Step 1c: the depth at texel centre (px, py) from the barycentric weights l0..l2 (with the
// perspective-corrected weights in m0..m2 for the alpha test). False when behind the eye.
[[gnu::always_inline]] inline bool texelDepth(const RasterContext& ctx, const SetupTri& s, double px, double py,
                                              double l0, double l1, double l2, double& z, double (&m)[3]) {
    m[0] = l0;
    m[1] = l1;
    m[2] = l2;
    if (!ctx.perspective) {
        z = l0 * s.attr[0] + l1 * s.attr[1] + l2 * s.attr[2];
        return true;
    }
    const double inv_w = l0 * s.attr[0] + l1 * s.attr[1] + l2 * s.attr[2];
    if (!(inv_w > 0.0)) return false;
    z = 1.0 / inv_w;
    m[0] = l0 * s.attr[0] * z;
    m[1] = l1 * s.attr[1] * z;
    m[2] = l2 * s.attr[2] * z;
    if (ctx.radial) {
        const double xn = 2.0 * px / ctx.W - 1.0, yn = ctx.sy * (1.0 - 2.0 * py / ctx.H);
        const double vx = (xn + ctx.p20) / ctx.p00, vy = (yn + ctx.p21) / ctx.p11;
        z *= std::sqrt(vx * vx + vy * vy + 1.0);
    }
    return true;
}

// Step 1b′: the centres a small triangle covers, found in setup with the band's exact test. A
// triangle whose unclamped box holds at most kMaskTexels centres is dropped when it covers none,
// else its box shrinks to the covered centres and `mask` gets bit (j − y0)·w + (i − x0) for each,
// so that the band evaluates only those. Most triangles of dense meshes are a few texels wide,
// and many cover no centre.
constexpr int kMaskTexels = 32;

bool coverSmall(SetupTri& s) {
    const Coverage cov(s.v[0], s.v[1], s.v[2]);
    const int w0 = s.x1 - s.x0 + 1;
    std::uint32_t hit = 0, cols = 0;  // over the clamped box; columns with a covered centre
    int y0 = s.y1 + 1, y1 = s.y0 - 1;
    for (int j = s.y0; j <= s.y1; ++j) {
        const double py = j + 0.5;
        const double r0 = cov.c0.rowTerm(py), r1 = cov.c1.rowTerm(py), r2 = cov.c2.rowTerm(py);
        std::uint32_t row = 0;
        for (int i = s.x0; i <= s.x1; ++i) {  // branch-free: the centres of a small box are unpredictable
            const double px = i + 0.5;
            const double e0 = cov.c0.at(r0, px), e1 = cov.c1.at(r1, px), e2 = cov.c2.at(r2, px);
            const bool in = ((e0 > 0.0) | ((e0 == 0.0) & cov.tl0)) & ((e1 > 0.0) | ((e1 == 0.0) & cov.tl1)) &
                            ((e2 > 0.0) | ((e2 == 0.0) & cov.tl2));
            row |= std::uint32_t(in) << (i - s.x0);
        }
        if (row == 0) continue;
        hit |= row << ((j - s.y0) * w0);
        cols |= row;
        y0 = std::min(y0, j);
        y1 = std::max(y1, j);
    }
    const int x0 = s.x0 + std::countr_zero(cols), x1 = s.x0 + 31 - std::countl_zero(cols);
    if (hit == 0) return false;
    const int w = x1 - x0 + 1;
    s.mask = 0;
    for (std::uint32_t m = hit; m != 0; m &= m - 1) {
        const int bit = std::countr_zero(m), j = s.y0 + bit / w0, i = s.x0 + bit % w0;
        s.mask |= 1u << ((j - y0) * w + (i - x0));
    }
    s.x0 = x0;
    s.x1 = x1;
    s.y0 = y0;
    s.y1 = y1;
    return true;
}

// Step 1b: one triangle of the clipped polygon in image space: projection, facing and culling,
// orientation, clamped bounding box and depth bound. False when it draws nothing.
bool setupTriangle(const RasterContext& ctx, const SceneTriangle& st, bool double_sided, bool unclipped,
                   const ClipVert* const (&cv)[3], SetupTri& s, glm::dvec3 (&b)[3]) {
    glm::dvec2 ndc[3];
    bool bad = false;
    for (int k = 0; k < 3; ++k) {
        const double w = cv[k]->c.w;
        if (!(w > 0.0)) bad = true;
        ndc[k] = glm::dvec2(cv[k]->c.x / w, cv[k]->c.y / w);
        s.v[k] = glm::dvec2((ndc[k].x + 1.0) * 0.5 * ctx.W, (1.0 - ctx.sy * ndc[k].y) * 0.5 * ctx.H);
        if (ctx.perspective) {
            s.attr[k] = 1.0 / w;
        } else {
            // −z_view from the view matrix (affine in image space)
            const glm::dvec3& b3 = cv[k]->b;
            const glm::dvec3 p = unclipped ? st.p[k] : st.p[0] * b3.x + st.p[1] * b3.y + st.p[2] * b3.z;
            s.attr[k] = -(ctx.vz.x * p.x + ctx.vz.y * p.y + ctx.vz.z * p.z + ctx.vz.w);
        }
    }
    if (bad) return false;
    const double area_ndc =
        (ndc[1].x - ndc[0].x) * (ndc[2].y - ndc[0].y) - (ndc[2].x - ndc[0].x) * (ndc[1].y - ndc[0].y);
    if (area_ndc == 0.0 || !std::isfinite(area_ndc)) return false;
    if (!double_sided) {
        const bool front = area_ndc > 0.0;
        if (ctx.cull == CullMode::Back && !front) return false;
        if (ctx.cull == CullMode::Front && front) return false;
    }
    // orient so that the edge functions are >= 0 inside
    b[0] = cv[0]->b;
    b[1] = cv[1]->b;
    b[2] = cv[2]->b;
    if (edgeFn(s.v[0], s.v[1], s.v[2].x, s.v[2].y) < 0.0) {
        std::swap(s.v[1], s.v[2]);
        std::swap(s.attr[1], s.attr[2]);
        std::swap(b[1], b[2]);
    }
    const double xmin = std::min({s.v[0].x, s.v[1].x, s.v[2].x}), xmax = std::max({s.v[0].x, s.v[1].x, s.v[2].x});
    const double ymin = std::min({s.v[0].y, s.v[1].y, s.v[2].y}), ymax = std::max({s.v[0].y, s.v[1].y, s.v[2].y});
    // texel centres c = i + 0.5 with xmin <= c <= xmax
    const double fx0 = std::ceil(xmin - 0.5), fx1 = std::floor(xmax - 0.5);
    const double fy0 = std::ceil(ymin - 0.5), fy1 = std::floor(ymax - 0.5);
    if (fx1 < 0 || fy1 < 0 || fx0 > ctx.W - 1 || fy0 > ctx.H - 1 || fx0 > fx1 || fy0 > fy1) return false;
    s.x0 = int(std::max(fx0, 0.0));
    s.x1 = int(std::min(fx1, double(ctx.W - 1)));
    s.y0 = int(std::max(fy0, 0.0));
    s.y1 = int(std::min(fy1, double(ctx.H - 1)));
    // every stored value is float(z) with z >= this bound (radial >= view depth)
    s.zmin = float(ctx.perspective ? 1.0 / std::max({s.attr[0], s.attr[1], s.attr[2]})
                                   : std::min({s.attr[0], s.attr[1], s.attr[2]}));
    // the band draws nothing unless the oriented area is positive (as computed there)
    if (!(edgeFn(s.v[0], s.v[1], s.v[2].x, s.v[2].y) > 0.0)) return false;
    return (fx1 - fx0 + 1.0) * (fy1 - fy0 + 1.0) > kMaskTexels || coverSmall(s);
}

// Step 1d: the covered texels of a small triangle without alpha test as fragments (j, i, z);
// the same arithmetic as the band's (rasterTriangle()), so the same bytes.
struct LocalFragment {
    std::uint32_t j, i;
    float z;
};

void emitFragments(const RasterContext& ctx, const SetupTri& s, std::vector<LocalFragment>& out) {
    const glm::dvec2 &a = s.v[0], &b = s.v[1], &c = s.v[2];
    const Coverage cov(a, b, c);
    const double inv_area = 1.0 / edgeFn(a, b, c.x, c.y);
    const int w = s.x1 - s.x0 + 1;
    for (std::uint32_t m = s.mask; m != 0; m &= m - 1) {
        const int bit = std::countr_zero(m), j = s.y0 + bit / w, i = s.x0 + bit % w;
        const double py = j + 0.5, px = i + 0.5;
        const double e0 = cov.c0.at(cov.c0.rowTerm(py), px), e1 = cov.c1.at(cov.c1.rowTerm(py), px),
                     e2 = cov.c2.at(cov.c2.rowTerm(py), px);
        double z, mw[3];
        if (!texelDepth(ctx, s, px, py, e0 * inv_area, e1 * inv_area, e2 * inv_area, z, mw)) continue;
        out.push_back({std::uint32_t(j), std::uint32_t(i), float(z)});
    }
}

// Counting sort of `items` into `out` by band (an item over several bands goes into each), in
// item order within a band; start gets nbands + 1 offsets.
template <class Item, class Out, class Bands, class Convert>
void groupByBand(const std::vector<Item>& items, int nbands, Bands bands, Convert convert, std::unique_ptr<Out[]>& out,
                 std::vector<std::uint32_t>& start) {
    start.assign(std::size_t(nbands) + 1, 0);
    for (const Item& it : items) {
        const auto [b0, b1] = bands(it);
        for (int b = b0; b <= b1; ++b) start[std::size_t(b) + 1]++;
    }
    for (int b = 0; b < nbands; ++b) start[std::size_t(b) + 1] += start[std::size_t(b)];
    out.reset(new Out[start[std::size_t(nbands)]]);
    thread_local std::vector<std::uint32_t> fill;
    fill.assign(start.begin(), start.end() - 1);
    for (const Item& it : items) {
        const auto [b0, b1] = bands(it);
        for (int b = b0; b <= b1; ++b) out[fill[std::size_t(b)]++] = convert(it, b);
    }
}

// Step 1: triangles [begin, end) set up into one chunk, grouped by band. Small triangles
// without alpha test become fragments (a tenth of the bytes of a set-up triangle or less).
void setupChunk(const RasterContext& ctx, std::size_t begin, std::size_t end, Chunk& ch) {
    thread_local std::vector<SetupTri> local;
    thread_local std::vector<LocalFragment> frags;
    local.clear();
    frags.clear();
    ch.drawn = 0;
    const bool fragments_fit = ctx.W <= (1 << 27);
    for (std::size_t t = begin; t < end; ++t) {
        const SceneTriangle& st = ctx.scene.triangles[t];
        const SceneMaterial& mat = ctx.scene.materials[st.material];
        const bool needs_alpha = mat.alpha_mode == AlphaMode::Mask && mat.texture >= 0 && st.uv >= 0;
        ClipVert poly[4];
        bool unclipped = false;
        const int np = clipNear(ctx, st, poly, unclipped);
        for (int f = 1; f + 1 < np; ++f) {
            const ClipVert* const cv[3] = {&poly[0], &poly[f], &poly[f + 1]};
            SetupTri s;
            s.bary = -1;
            s.mask = 0;
            glm::dvec3 b[3];
            if (!setupTriangle(ctx, st, mat.double_sided, unclipped, cv, s, b)) continue;
            ++ch.drawn;
            s.tri = std::uint32_t(t);
            if (s.mask != 0 && !needs_alpha && fragments_fit) {
                emitFragments(ctx, s, frags);
                continue;
            }
            if (needs_alpha) {
                s.bary = std::int32_t(ch.bary.size());
                ch.bary.push_back({b[0], b[1], b[2]});
            }
            local.push_back(s);
        }
    }
    const int nbands = (ctx.H + kBandRows - 1) / kBandRows;
    groupByBand(
        local, nbands, [](const SetupTri& s) { return std::pair(s.y0 / kBandRows, s.y1 / kBandRows); },
        [](const SetupTri& s, int) { return s; }, ch.tris, ch.band_start);
    groupByBand(
        frags, nbands, [](const LocalFragment& f) { return std::pair(int(f.j) / kBandRows, int(f.j) / kBandRows); },
        [](const LocalFragment& f, int) {
            return Fragment{f.i * kBandRows + f.j % kBandRows, f.z};
        },
        ch.frags, ch.frag_start);
}

// Step 3a: coarse depth rejection (exact). The band is cut into kTile-wide tiles whose maximum
// bounds every stored value from above (refreshed lazily; a stale value is larger, hence still
// safe). A triangle skips a tile when float(zmin) >= that maximum: none of its texels could pass
// the depth test there. The output is the same as without this step.
constexpr int kTile = 16;

class TileCuller {
public:
    TileCuller(const std::vector<float>& depth, int W, int row0, int row1)
        : m_depth(depth),
          m_W(W),
          m_row0(row0),
          m_row1(row1),
          m_max(std::size_t((W + kTile - 1) / kTile), std::numeric_limits<float>::infinity()),
          m_writes(m_max.size(), 0) {}

    // Narrows [s.x0, s.x1] to the tiles s may still write; false when none is left.
    bool columns(const SetupTri& s, int& cx0, int& cx1) {
        int tx0 = s.x0 / kTile, tx1 = s.x1 / kTile;
        while (tx0 <= tx1 && hidden(s, tx0)) ++tx0;
        while (tx1 >= tx0 && hidden(s, tx1)) --tx1;
        if (tx0 > tx1) return false;
        cx0 = std::max(s.x0, tx0 * kTile);
        cx1 = std::min(s.x1, tx1 * kTile + kTile - 1);
        return true;
    }

    void wrote(int i) { ++m_writes[std::size_t(i / kTile)]; }

private:
    bool hidden(const SetupTri& s, int t) {
        if (m_writes[std::size_t(t)] >= 4) refresh(t);
        return s.zmin >= m_max[std::size_t(t)];
    }

    // The maximum over kTile independent column maxima (stored depths are never NaN, so the
    // order of the maxima does not matter), which the compiler keeps in vector registers.
    void refresh(int t) {
        const int c0 = t * kTile, c1 = std::min(m_W, c0 + kTile);
        float m = -std::numeric_limits<float>::infinity();
        if (c1 - c0 == kTile) {
            float col[kTile];
            std::fill(col, col + kTile, m);
            for (int j = m_row0; j <= m_row1; ++j) {
                const float* rw = m_depth.data() + std::size_t(j) * m_W + c0;
                for (int k = 0; k < kTile; ++k) col[k] = std::max(col[k], rw[k]);
            }
            for (float v : col) m = std::max(m, v);
        } else {
            for (int j = m_row0; j <= m_row1; ++j) {
                const float* rw = m_depth.data() + std::size_t(j) * m_W;
                for (int i = c0; i < c1; ++i) m = std::max(m, rw[i]);
            }
        }
        m_max[std::size_t(t)] = m;
        m_writes[std::size_t(t)] = 0;
    }

    const std::vector<float>& m_depth;
    int m_W, m_row0, m_row1;
    std::vector<float> m_max;
    std::vector<int> m_writes;
};

// Step 3b: the centres of row j that may be inside: from the three edges,
// E(x) = dx·(py − y0) − dy·(x − x0), the centres i + 0.5 with E >= 0 lie on one side of the
// root. The bounds are conservative (±1e-6 texel); the exact test decides. False when empty.
bool rowSpan(const SpanEdge (&span)[3], double py, int cx0, int cx1, int& i0, int& i1) {
    double lo = cx0, hi = cx1;
    for (const SpanEdge& se : span) {
        if (se.dy == 0.0) {
            if (se.dx * (py - se.y0) < 0.0) return false;
            continue;
        }
        const double root = se.x0 + se.dx * (py - se.y0) * se.inv_dy - 0.5;
        if (se.dy < 0.0)
            lo = std::max(lo, root - 1e-6);  // inside for x > root
        else
            hi = std::min(hi, root + 1e-6);  // inside for x < root
    }
    i0 = int(std::ceil(lo));
    i1 = int(std::floor(hi));
    return true;
}

// One set-up triangle's edges.
struct TriangleEdges {
    Coverage cov;
    SpanEdge span[3];
    double inv_area;

    TriangleEdges(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c, double area)
        : cov(a, b, c), span{SpanEdge(b, c), SpanEdge(c, a), SpanEdge(a, b)}, inv_area(1.0 / area) {}
};

// Step 3d: texel (i, j) of `row`, covered by s with edge values e0..e2: depth, depth test and
// alpha test.
[[gnu::always_inline]] inline void drawTexel(const RasterContext& ctx, const Chunk& ch, const SetupTri& s, int i, int j,
                                             double e0, double e1, double e2, double inv_area, float* row,
                                             TileCuller& culler) {
    double z, m[3];
    if (!texelDepth(ctx, s, i + 0.5, j + 0.5, e0 * inv_area, e1 * inv_area, e2 * inv_area, z, m)) return;
    const float zf = float(z);
    if (!(zf < row[i])) return;
    if (s.bary >= 0) {
        const auto& bb = ch.bary[std::size_t(s.bary)];
        const glm::dvec3 o = m[0] * bb[0] + m[1] * bb[1] + m[2] * bb[2];
        if (!alphaCovers(ctx.scene, s.tri, o.x, o.y, o.z)) return;
    }
    row[i] = zf;
    culler.wrote(i);
}

// Step 3d′: one triangle into rows [ya, yb] and columns [cx0, cx1] of the band.
void rasterTriangle(const RasterContext& ctx, const Chunk& ch, const SetupTri& s, int cx0, int cx1, int ya, int yb,
                    std::vector<float>& depth, TileCuller& culler) {
    const glm::dvec2 &a = s.v[0], &b = s.v[1], &c = s.v[2];
    const double area = edgeFn(a, b, c.x, c.y);
    if (!(area > 0.0)) return;
    if (s.mask != 0) {  // the covered centres are known: only their edge values are needed
        const Coverage cov(a, b, c);
        const double inv_area = 1.0 / area;
        const int w = s.x1 - s.x0 + 1;
        for (std::uint32_t m = s.mask; m != 0; m &= m - 1) {
            const int bit = std::countr_zero(m), j = s.y0 + bit / w, i = s.x0 + bit % w;
            if (j < ya || j > yb || i < cx0 || i > cx1) continue;
            const double py = j + 0.5, px = i + 0.5;
            const double e0 = cov.c0.at(cov.c0.rowTerm(py), px), e1 = cov.c1.at(cov.c1.rowTerm(py), px),
                         e2 = cov.c2.at(cov.c2.rowTerm(py), px);
            drawTexel(ctx, ch, s, i, j, e0, e1, e2, inv_area, depth.data() + std::size_t(j) * ctx.W, culler);
        }
        return;
    }
    const TriangleEdges e(a, b, c, area);
    for (int j = ya; j <= yb; ++j) {
        const double py = j + 0.5;
        int i0 = 0, i1 = -1;
        if (!rowSpan(e.span, py, cx0, cx1, i0, i1)) continue;
        float* row = depth.data() + std::size_t(j) * ctx.W;
        const double r0 = e.cov.c0.rowTerm(py), r1 = e.cov.c1.rowTerm(py), r2 = e.cov.c2.rowTerm(py);
        for (int i = i0; i <= i1; ++i) {
            double e0, e1, e2;
            if (e.cov.covers(r0, r1, r2, i + 0.5, e0, e1, e2))
                drawTexel(ctx, ch, s, i, j, e0, e1, e2, e.inv_area, row, culler);
        }
    }
}

// Step 3e: keys (zmin, position) sorted by zmin, ties in position order: an LSD radix sort on
// the order-preserving unsigned image of the float (stable, so positions stay ascending).
void sortByDepth(std::vector<std::uint64_t>& keys, std::vector<std::uint64_t>& tmp) {
    std::uint32_t count[4][256] = {};
    for (std::uint64_t& k : keys) {
        const auto u = std::uint32_t(k >> 32);
        const std::uint32_t o = (u & 0x80000000u) ? ~u : (u | 0x80000000u);
        k = (std::uint64_t(o) << 32) | (k & 0xffffffffu);
        for (int d = 0; d < 4; ++d) ++count[d][(o >> (8 * d)) & 0xffu];
    }
    tmp.resize(keys.size());
    for (int d = 0; d < 4; ++d) {
        std::uint32_t* c = count[d];
        if (std::find(c, c + 256, std::uint32_t(keys.size())) != c + 256) continue;  // one value: no reorder
        std::uint32_t sum = 0;
        for (int v = 0; v < 256; ++v) sum += std::exchange(c[v], sum);
        for (const std::uint64_t k : keys) tmp[c[(k >> (32 + 8 * d)) & 0xffu]++] = k;
        keys.swap(tmp);
    }
}

// Step 3: one band. Its triangles are copied from the chunks' band slices (sequential reads)
// into one array. Triangles are visited front to back (by zmin) where they overlap, so that
// near surfaces fill the tiles first; sorting pays only above 2× overdraw of bounding boxes.
// The output does not depend on the order at all (the minimum is order-free).
void rasterBand(const RasterContext& ctx, const std::vector<Chunk>& chunks, long long band, std::vector<float>& depth) {
    const int row0 = int(band) * kBandRows, row1 = std::min(ctx.H - 1, row0 + kBandRows - 1);
    thread_local std::vector<SetupTri> tris;
    thread_local std::vector<std::uint64_t> order, tmp;
    tris.clear();
    order.clear();
    long long boxes = 0;
    for (const Chunk& ch : chunks) {
        const std::size_t k0 = ch.band_start[std::size_t(band)], k1 = ch.band_start[std::size_t(band) + 1];
        for (std::size_t k = k0; k < k1; ++k) {
            const SetupTri& t = ch.tris[k];
            boxes += (long long)(t.x1 - t.x0 + 1) * (std::min(t.y1, row1) - std::max(t.y0, row0) + 1);
            std::uint32_t zbits;
            std::memcpy(&zbits, &t.zmin, sizeof zbits);
            order.push_back((std::uint64_t(zbits) << 32) | std::uint32_t(tris.size()));
            tris.push_back(t);
        }
    }
    if (boxes > 2LL * ctx.W * (row1 - row0 + 1)) sortByDepth(order, tmp);
    TileCuller culler(depth, ctx.W, row0, row1);
    for (const Chunk& ch : chunks)  // fragments first: they lower the tiles' bounds for the rest
        for (std::size_t k = ch.frag_start[std::size_t(band)]; k < ch.frag_start[std::size_t(band) + 1]; ++k) {
            const Fragment f = ch.frags[k];
            const int i = int(f.at / kBandRows);
            float& d = depth[std::size_t(row0 + int(f.at % kBandRows)) * ctx.W + std::size_t(i)];
            if (f.z < d) {
                d = f.z;
                culler.wrote(i);
            }
        }
    constexpr std::size_t kAhead = 8;  // the sorted visit is a random walk through `tris`
    for (std::size_t k = 0; k < order.size(); ++k) {
        if (k + kAhead < order.size()) {
            const char* next = reinterpret_cast<const char*>(&tris[order[k + kAhead] & 0xffffffffu]);
            __builtin_prefetch(next);
            __builtin_prefetch(next + sizeof(SetupTri) - 1);
        }
        const SetupTri& t = tris[order[k] & 0xffffffffu];
        int cx0 = 0, cx1 = 0;
        if (!culler.columns(t, cx0, cx1)) continue;
        rasterTriangle(ctx, chunks[t.tri / kSetupChunk], t, cx0, cx1, std::max(t.y0, row0), std::min(t.y1, row1), depth,
                       culler);
    }
}

}  // namespace

Result<std::vector<float>> rasterizeDepth(const Scene& scene, const RasterView& rv, const ExecOptions& exec,
                                          RasterStats* stats) {
    if (rv.width <= 0 || rv.height <= 0 || (long long)rv.width * rv.height > (1LL << 30))
        return makeError(ErrorCode::InvalidArgument, "depth map size must be positive and at most 2^30 texels");
    if (rv.row_zero_ndc_y != 1 && rv.row_zero_ndc_y != -1)
        return makeError(ErrorCode::InvalidArgument, "rowZeroNdcY must be +1 or -1");
    const RasterContext ctx(scene, rv);
    const std::size_t ntri = scene.triangles.size();
    std::vector<Chunk> chunks((ntri + kSetupChunk - 1) / kSetupChunk);
    parallelFor(exec, (long long)chunks.size(), [&](long long ci) {
        const std::size_t begin = std::size_t(ci) * kSetupChunk;
        setupChunk(ctx, begin, std::min(ntri, begin + kSetupChunk), chunks[std::size_t(ci)]);
    });
    std::vector<float> depth(std::size_t(ctx.W) * ctx.H, std::numeric_limits<float>::infinity());
    const int nbands = (ctx.H + kBandRows - 1) / kBandRows;
    // Bands are independent (each writes its own rows): with a progress callback they run in
    // batches of about 1/64 of the map, the callback called between batches with (bands done,
    // bands); without, in one parallelFor.
    const long long batch = exec.progress ? std::max<long long>(2LL * resolvedThreads(exec), nbands / 64) : nbands;
    for (long long b0 = 0; b0 < nbands; b0 += batch) {
        const long long nb = std::min<long long>(batch, nbands - b0);
        parallelFor(exec, nb, [&](long long b) { rasterBand(ctx, chunks, b0 + b, depth); });
        if (exec.progress) exec.progress(b0 + nb, nbands);
    }
    if (stats) {
        stats->triangles_in = (long long)ntri;
        stats->triangles_drawn = 0;
        for (const Chunk& ch : chunks) stats->triangles_drawn += ch.drawn;
    }
    return depth;
}

}  // namespace probe
