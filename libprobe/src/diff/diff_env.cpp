// SPDX-License-Identifier: Apache-2.0
// Environment / irradiance map comparison (docs/probediff.md#environment-and-irradiance-maps): per-texel relative error
// weighted by the exact texel solid angles of envmap_layout.h, and the resampling of one layout
// onto another for --resample.
#include <probe/diff.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace probe {

namespace {

struct TexelRel {
    double rel, omega;
};

// The smallest r such that the weight of {rel <= r} reaches `p` of the total weight.
double weightedPercentile(std::vector<TexelRel>& v, double p) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end(), [](const TexelRel& x, const TexelRel& y) { return x.rel < y.rel; });
    double total = 0.0;
    for (const TexelRel& t : v) total += t.omega;
    double acc = 0.0;
    for (const TexelRel& t : v) {
        acc += t.omega;
        if (acc >= p * total) return t.rel;
    }
    return v.back().rel;
}

double channelValue(const float* px, int channel, const glm::dvec3& w) {
    return channel < 3 ? double(px[channel]) : w.x * px[0] + w.y * px[1] + w.z * px[2];
}

}  // namespace

Result<EnvDiff> diffEnvironment(const EnvLayout& layout, const float* a, const float* b, const EnvDiffOptions& opt) {
    if (Status st = validateLayout(layout); !st) return makeError(ErrorCode::InvalidArgument, st.error().message);
    if (!(opt.percentile >= 0.0 && opt.percentile <= 1.0))
        return makeError(ErrorCode::InvalidArgument, "percentile must be in [0, 1]");
    const TexelGeometryTable geo(layout);
    const int images = imageCount(layout);
    const size_t per = size_t(layout.width) * size_t(layout.height);
    std::vector<double> omega(per * size_t(images));
    for (int im = 0; im < images; ++im)
        for (int y = 0; y < layout.height; ++y)
            for (int x = 0; x < layout.width; ++x)
                omega[size_t(im) * per + size_t(y) * layout.width + x] = geo(im, x, y).solid_angle;

    EnvDiff out;
    out.layout = layout;
    for (double o : omega) out.texels += o > 0.0;
    for (int ch = 0; ch < 4; ++ch) {
        // eps = 1e-3 * solid-angle-weighted mean |B| (over finite texels), as compareIrradiance
        double sum_w = 0.0, sum_b = 0.0;
        for (size_t k = 0; k < omega.size(); ++k) {
            const double vb = channelValue(b + 3 * k, ch, opt.luminance);
            if (omega[k] > 0.0 && std::isfinite(vb)) {
                sum_w += omega[k];
                sum_b += omega[k] * std::abs(vb);
            }
        }
        const double eps = sum_w > 0.0 ? 1e-3 * sum_b / sum_w : 0.0;
        EnvChannelDiff& d = out.channels[size_t(ch)];
        std::vector<TexelRel> rels;
        rels.reserve(size_t(out.texels));
        double sum_rel = 0.0, sum_rel2 = 0.0, total = 0.0;
        d.max_rel = -1.0;
        for (size_t k = 0; k < omega.size(); ++k) {
            if (!(omega[k] > 0.0)) continue;
            const double va = channelValue(a + 3 * k, ch, opt.luminance),
                         vb = channelValue(b + 3 * k, ch, opt.luminance);
            const double diff = va == vb ? 0.0 : std::abs(va - vb);
            const double den = std::max(std::abs(vb), eps);
            double rel =
                diff == 0.0 ? 0.0
                            : (std::isfinite(diff) && den > 0.0 ? diff / den : std::numeric_limits<double>::infinity());
            if (std::isnan(rel)) rel = std::numeric_limits<double>::infinity();
            rels.push_back({rel, omega[k]});
            sum_rel += omega[k] * rel;
            sum_rel2 += omega[k] * rel * rel;
            total += omega[k];
            if (diff > d.max_abs || std::isnan(diff))
                d.max_abs = std::isnan(diff) ? std::numeric_limits<double>::infinity() : diff;
            if (rel > d.max_rel) {
                d.max_rel = rel;
                d.worst_image = int(k / per);
                d.worst_y = int((k % per) / size_t(layout.width));
                d.worst_x = int(k % size_t(layout.width));
                d.worst_a = va;
                d.worst_b = vb;
            }
        }
        d.max_rel = std::max(d.max_rel, 0.0);
        d.mean_rel = total > 0.0 ? sum_rel / total : 0.0;
        d.rms_rel = total > 0.0 ? std::sqrt(sum_rel2 / total) : 0.0;
        d.percentile_rel = weightedPercentile(rels, opt.percentile);
        d.worst_dir = geo(d.worst_image, d.worst_x, d.worst_y).dir;
    }
    return out;
}

namespace {

// Layouts whose texels are the GL face grid of cubeFaceDirection() (in any arrangement).
bool glCube(Layout l) {
    return l == Layout::HCross || l == Layout::VCross || l == Layout::HStrip || l == Layout::VStrip ||
           l == Layout::Cube3x2 || l == Layout::Faces;
}

struct Source {
    const EnvLayout& layout;
    const float* rgb;
    const TexelGeometryTable& geo;
    size_t per;  // texels per image
    glm::dvec3 texel(int image, int x, int y) const {
        const float* p = rgb + 3 * (size_t(image) * per + size_t(y) * layout.width + x);
        return glm::dvec3(p[0], p[1], p[2]);
    }
    // The texel a direction falls in (false: the layout cannot represent it).
    bool nearest(const glm::dvec3& d, glm::dvec3& v) const {
        int im = 0;
        double px = 0.0, py = 0.0;
        if (!directionToPixel(layout, d, im, px, py)) return false;
        v = texel(im, std::clamp(int(std::floor(px)), 0, layout.width - 1),
                  std::clamp(int(std::floor(py)), 0, layout.height - 1));
        return true;
    }
};

// GL cubes: bilinear on the face grid around d. A stencil corner beyond the face edge is a
// point of the extended face plane; it lies on the first texel-centre row of the neighbouring
// face, where it is interpolated along that row (beyond = false: corners off that face dropped).
bool sampleGlCube(const Source& src, const glm::dvec3& d, glm::dvec3& out, bool beyond = true) {
    const int n = cubeFaceSize(src.layout);
    int face = 0;
    double s = 0.0, t = 0.0;
    cubeFaceCoords(d, face, s, t);
    const double u = s * n - 0.5, v = t * n - 0.5;
    const int i0 = int(std::floor(u)), j0 = int(std::floor(v));
    const double fx = u - i0, fy = v - j0;
    glm::dvec3 acc(0.0);
    double wsum = 0.0;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            const double w = (i ? fx : 1.0 - fx) * (j ? fy : 1.0 - fy);
            const int fi = i0 + i, fj = j0 + j;
            const bool inside = fi >= 0 && fi < n && fj >= 0 && fj < n;
            if (w == 0.0 || (!inside && !beyond)) continue;
            const glm::dvec3 c_dir = cubeFaceDirection(face, (fi + 0.5) / n, (fj + 0.5) / n);
            glm::dvec3 c;
            if (!(inside ? src.nearest(c_dir, c) : sampleGlCube(src, c_dir, c, false))) return false;
            acc += w * c;
            wsum += w;
        }
    if (!(wsum > 0.0)) return src.nearest(d, out);
    out = acc / wsum;
    return true;
}

// Other layouts: bilinear between the pixel centres around the direction's position (lat-long
// wraps at the seam; exrcube stays on the face); neighbours outside the map are dropped.
bool samplePixels(const Source& src, const glm::dvec3& d, glm::dvec3& out) {
    const EnvLayout& l = src.layout;
    int im = 0;
    double px = 0.0, py = 0.0;
    if (!directionToPixel(l, d, im, px, py)) return false;
    const int cx = std::clamp(int(std::floor(px)), 0, l.width - 1),
              cy = std::clamp(int(std::floor(py)), 0, l.height - 1);
    auto faceOf = [](const glm::dvec3& dir) {
        int f;
        double s, t;
        cubeFaceCoords(dir, f, s, t);
        return f;
    };
    const bool exr_cube = l.layout == Layout::ExrCube;
    const int face = exr_cube ? faceOf(src.geo(im, cx, cy).dir) : 0;
    const int x0 = int(std::floor(px - 0.5)), y0 = int(std::floor(py - 0.5));
    const double fx = px - 0.5 - x0, fy = py - 0.5 - y0;
    glm::dvec3 acc(0.0);
    double wsum = 0.0;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            int sx = x0 + i;
            const int sy = y0 + j;
            if (l.layout == Layout::LatLong) sx = (sx % l.width + l.width) % l.width;
            if (sx < 0 || sx >= l.width || sy < 0 || sy >= l.height) continue;
            const TexelGeometry g = src.geo(im, sx, sy);
            if (!(g.solid_angle > 0.0) || (exr_cube && faceOf(g.dir) != face)) continue;
            const double w = (i ? fx : 1.0 - fx) * (j ? fy : 1.0 - fy);
            acc += w * src.texel(im, sx, sy);
            wsum += w;
        }
    out = wsum > 0.0 ? acc / wsum : src.texel(im, cx, cy);
    return true;
}

}  // namespace

Result<std::vector<float>> resampleEnvironment(const EnvLayout& src, const float* rgb, const EnvLayout& dst) {
    for (const EnvLayout* l : {&src, &dst})
        if (Status st = validateLayout(*l); !st) return makeError(ErrorCode::InvalidArgument, st.error().message);
    const TexelGeometryTable sg(src), dg(dst);
    const Source source{src, rgb, sg, size_t(src.width) * size_t(src.height)};
    const int dimages = imageCount(dst);
    std::vector<float> out(size_t(dimages) * size_t(dst.width) * size_t(dst.height) * 3, 0.0f);
    for (int im = 0; im < dimages; ++im)
        for (int y = 0; y < dst.height; ++y)
            for (int x = 0; x < dst.width; ++x) {
                const TexelGeometry t = dg(im, x, y);
                glm::dvec3 v(0.0);
                if (!(t.solid_angle > 0.0)) continue;
                if (!(glCube(src.layout) ? sampleGlCube(source, t.dir, v) : samplePixels(source, t.dir, v))) continue;
                float* o = out.data() + 3 * ((size_t(im) * dst.height + y) * dst.width + x);
                for (int c = 0; c < 3; ++c) o[c] = float(v[c]);
            }
    return out;
}

}  // namespace probe
