// SPDX-License-Identifier: Apache-2.0
// The sun as a light: extraction and the disc's irradiance (docs/sun.md).
#include <probe/sun.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <unordered_set>

namespace probe {
namespace {

constexpr double kPi = 3.14159265358979323846;

double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

bool finite3(const float* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// The geometry of every texel and the sphere neighbourhood of the layout (docs/sun.md#region).
class SphereTexels {
public:
    explicit SphereTexels(const EnvLayout& env) : m_env(env), m_table(env) {
        m_w = env.width;
        m_h = env.height;
        m_count = (long long)imageCount(env) * m_w * m_h;
        m_geo.resize(size_t(m_count));
        for (int im = 0; im < imageCount(env); ++im)
            for (int j = 0; j < m_h; ++j)
                for (int i = 0; i < m_w; ++i) m_geo[size_t(index(im, i, j))] = m_table(im, i, j);
        const bool cube =
            env.layout != Layout::LatLong && env.layout != Layout::Angular && env.layout != Layout::MirrorBall;
        m_cube = cube;
        if (env.layout == Layout::LatLong)
            m_step = kPi / (env.convention == LatLongConvention::OpenExr ? std::max(1, m_h - 1) : m_h);
        else if (cube)
            m_step = 2.0 / std::max(1, env.layout == Layout::Faces ? m_w : cubeFaceSize(env));
        else
            m_step = 2.0 * kPi / m_w;
    }

    long long count() const { return m_count; }
    long long index(int im, int i, int j) const { return ((long long)im * m_h + j) * m_w + i; }
    const TexelGeometry& geo(long long t) const { return m_geo[size_t(t)]; }

    // Texels next to t on the sphere: its 8 image neighbours that are close on the sphere (a cube
    // layout stores faces side by side that do not touch), and the texels holding directions one
    // quarter, half and one texel step away in 8 directions (across seams, poles and face edges).
    void neighbours(long long t, std::vector<long long>& out) const {
        out.clear();
        const int im = int(t / ((long long)m_w * m_h));
        const int j = int((t / m_w) % m_h), i = int(t % m_w);
        const glm::dvec3 d = m_geo[size_t(t)].dir;
        for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
                const int ni = i + di, nj = j + dj;
                if ((di == 0 && dj == 0) || ni < 0 || nj < 0 || ni >= m_w || nj >= m_h) continue;
                const long long n = index(im, ni, nj);
                if (m_geo[size_t(n)].solid_angle <= 0.0) continue;
                if (m_cube && angleBetween(d, m_geo[size_t(n)].dir) > 4.0 * m_step) continue;
                out.push_back(n);
            }
        const glm::dvec3 a = std::abs(d.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
        const glm::dvec3 e1 = glm::normalize(glm::cross(d, a)), e2 = glm::cross(d, e1);
        for (double f : {0.25, 0.5, 1.0})
            for (int k = 0; k < 8; ++k) {
                const double az = k * kPi / 4.0, ang = f * m_step;
                const glm::dvec3 p = std::cos(ang) * d + std::sin(ang) * (std::cos(az) * e1 + std::sin(az) * e2);
                int pim = 0;
                double x = 0.0, y = 0.0;
                if (!directionToPixel(m_env, p, pim, x, y)) continue;
                const int pi = std::clamp(int(std::floor(x)), 0, m_w - 1);
                const int pj = std::clamp(int(std::floor(y)), 0, m_h - 1);
                const long long n = index(pim, pi, pj);
                if (n != t && m_geo[size_t(n)].solid_angle > 0.0) out.push_back(n);
            }
    }

    double step() const { return m_step; }

private:
    EnvLayout m_env;
    TexelGeometryTable m_table;
    int m_w = 0, m_h = 0;
    long long m_count = 0;
    bool m_cube = false;
    double m_step = 0.0;
    std::vector<TexelGeometry> m_geo;
};

// The connected region above `level` around `seed`, or empty when a texel of it lies farther than
// `limit` from the seed (the region is then not compact).
std::vector<long long> growRegion(const SphereTexels& st, const float* rgb, long long seed, double level, double limit,
                                  bool& too_large) {
    std::unordered_set<long long> seen{seed};
    std::deque<long long> queue{seed};
    std::vector<long long> region, nb;
    const glm::dvec3 centre = st.geo(seed).dir;
    too_large = false;
    while (!queue.empty()) {
        const long long t = queue.front();
        queue.pop_front();
        region.push_back(t);
        if (angleBetween(centre, st.geo(t).dir) > limit) {
            too_large = true;
            return {};
        }
        st.neighbours(t, nb);
        for (long long n : nb) {
            const float* p = rgb + 3 * n;
            if (!finite3(p) || luminance(p) < level || !seen.insert(n).second) continue;
            queue.push_back(n);
        }
    }
    std::sort(region.begin(), region.end());
    return region;
}

// The texels around the region: neighbours of region texels outside it, finite, with Omega > 0.
std::vector<long long> ringOf(const SphereTexels& st, const float* rgb, const std::vector<long long>& region) {
    const std::unordered_set<long long> in(region.begin(), region.end());
    std::unordered_set<long long> ring;
    std::vector<long long> nb;
    for (long long t : region) {
        st.neighbours(t, nb);
        for (long long n : nb)
            if (!in.count(n) && finite3(rgb + 3 * n)) ring.insert(n);
    }
    std::vector<long long> out(ring.begin(), ring.end());
    std::sort(out.begin(), out.end());
    return out;
}

// The fill: a plane a + b x + c y per channel, fitted by least squares (weights Omega) to the ring
// in gnomonic coordinates (x, y) about `centre`; the ring's mean when the fit is degenerate.
struct PlaneFill {
    glm::dvec3 centre, e1, e2;
    glm::dvec3 a{0.0}, b{0.0}, c{0.0};

    glm::dvec2 coords(const glm::dvec3& d) const {
        const double z = glm::dot(d, centre);
        return {glm::dot(d, e1) / z, glm::dot(d, e2) / z};
    }
    glm::dvec3 at(const glm::dvec3& d) const {
        const glm::dvec2 q = coords(d);
        return a + b * q.x + c * q.y;
    }
};

PlaneFill fitFill(const SphereTexels& st, const float* rgb, const std::vector<long long>& ring,
                  const glm::dvec3& centre) {
    PlaneFill f;
    f.centre = centre;
    const glm::dvec3 ax = std::abs(centre.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    f.e1 = glm::normalize(glm::cross(centre, ax));
    f.e2 = glm::cross(centre, f.e1);
    glm::dmat3 m(0.0);  // normal equations, symmetric
    glm::dvec3 r0(0.0), r1(0.0), r2(0.0);
    double wsum = 0.0;
    glm::dvec3 mean(0.0);
    for (long long t : ring) {
        const double w = st.geo(t).solid_angle;
        const glm::dvec2 q = f.coords(st.geo(t).dir);
        const glm::dvec3 v(rgb[3 * t], rgb[3 * t + 1], rgb[3 * t + 2]);
        const double basis[3] = {1.0, q.x, q.y};
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) m[k][r] += w * basis[r] * basis[k];
        r0 += w * v;
        r1 += w * q.x * v;
        r2 += w * q.y * v;
        wsum += w;
    }
    if (wsum <= 0.0) return f;
    mean = r0 / wsum;
    f.a = mean;
    // A plane needs the ring to surround the region: a well-conditioned 3x3 system.
    const double det = glm::determinant(m);
    const double scale = m[0][0] * m[1][1] * m[2][2];
    if (!(scale > 0.0) || !(det > 1e-9 * scale)) return f;
    const glm::dmat3 inv = glm::inverse(m);
    for (int ch = 0; ch < 3; ++ch) {
        const glm::dvec3 rhs(r0[ch], r1[ch], r2[ch]);
        const glm::dvec3 sol = inv * rhs;
        f.a[ch] = sol[0];
        f.b[ch] = sol[1];
        f.c[ch] = sol[2];
    }
    return f;
}

// Splits texel value v into residual r and sun s with r + s == v exactly in float, 0 <= r <= v
// for v >= 0 (docs/sun.md#separation): the fill clamped to [0, v]; then the one of r, s that is at
// least v/2 is the difference of two floats within a factor 2 of each other (exact, Sterbenz).
void split(float v, double fill, float& r, float& s) {
    if (!(v > 0.0f)) {
        r = v;
        s = 0.0f;
        return;
    }
    const float f = float(std::clamp(fill, 0.0, double(v)));
    if (f >= 0.5f * v) {
        r = f;
        s = v - f;
    } else {
        s = v - f;
        r = v - s;
    }
}

struct MapTotals {
    double flux = 0.0;  ///< sum of Y Omega over finite texels
    long long brightest = -1;
    double peak = -std::numeric_limits<double>::infinity();
};

MapTotals mapTotals(const SphereTexels& st, const float* rgb) {
    MapTotals m;
    for (long long t = 0; t < st.count(); ++t) {
        const double w = st.geo(t).solid_angle;
        const float* p = rgb + 3 * t;
        if (w <= 0.0 || !finite3(p)) continue;
        const double y = luminance(p);
        m.flux += y * w;
        if (y > m.peak) m.peak = y, m.brightest = t;
    }
    return m;
}

std::string degrees(double rad) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", rad * 180.0 / kPi);
    return buf;
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

Status checkOptions(const EnvLayout& env, const SunOptions& opt) {
    if (Status st = validateLayout(env); !st) return makeError(ErrorCode::InvalidArgument, st.error().message);
    if (!(opt.threshold > 0.0) || !std::isfinite(opt.threshold))
        return makeError(ErrorCode::InvalidArgument, "the sun threshold must be a positive number");
    if (!(opt.max_radius_deg > 0.0 && opt.max_radius_deg <= 45.0))
        return makeError(ErrorCode::InvalidArgument, "the sun's maximum radius must be in (0, 45] degrees");
    if (!(opt.min_share >= 0.0 && opt.min_share <= 1.0))
        return makeError(ErrorCode::InvalidArgument, "the sun's minimum share must be in [0, 1]");
    return {};
}

// The sun of a separated region: moments of the excess luminance (docs/sun.md#the-sun).
Sun measure(const SphereTexels& st, const SunExtraction& x, const glm::dmat3& transform, double flux) {
    Sun sun;
    glm::dvec3 m(0.0);
    double w = 0.0;
    for (size_t k = 0; k < x.texels.size(); ++k) {
        const TexelGeometry& g = st.geo(x.texels[k]);
        const float* e = &x.excess[3 * k];
        sun.illuminance += glm::dvec3(e[0], e[1], e[2]) * g.solid_angle;
        const double y = luminance(e) * g.solid_angle;
        m += y * g.dir;
        w += y;
    }
    const glm::dvec3 axis = glm::length(m) > 0.0 ? glm::normalize(m) : st.geo(x.texels.front()).dir;
    // A uniform cap of radius R has mean cos(theta) = (1 + cos R) / 2 about its axis.
    const double mean_cos = w > 0.0 ? std::min(1.0, glm::length(m) / w) : 1.0;
    const double one_minus_cos = 2.0 * (1.0 - mean_cos);
    sun.angular_radius = std::acos(std::clamp(1.0 - one_minus_cos, -1.0, 1.0));
    sun.solid_angle = 2.0 * kPi * one_minus_cos;
    for (long long t : x.texels) sun.extent = std::max(sun.extent, angleBetween(axis, st.geo(t).dir));
    sun.to_sun = glm::normalize(transform * axis);
    sun.share = flux > 0.0 ? w / flux : 0.0;
    sun.texel_count = (long long)x.texels.size();
    return sun;
}

}  // namespace

double Sun::intensity() const { return std::max({illuminance.x, illuminance.y, illuminance.z}); }

glm::dvec3 Sun::color() const {
    const double i = intensity();
    return i > 0.0 ? illuminance / i : glm::dvec3(0.0);
}

glm::dvec3 Sun::discRadiance() const { return solid_angle > 0.0 ? illuminance / solid_angle : glm::dvec3(0.0); }

Result<SunExtraction> extractSun(const EnvLayout& env, const float* rgb, const glm::dmat3& transform,
                                 const SunOptions& opt) {
    PROBE_TRY(checkOptions(env, opt));
    const SphereTexels st(env);
    SunExtraction x;
    x.residual.assign(rgb, rgb + 3 * st.count());
    const MapTotals tot = mapTotals(st, rgb);
    if (tot.brightest < 0 || !(tot.flux > 0.0)) {
        x.reason = "the map has no positive luminance";
        return x;
    }
    const double mean = tot.flux / (4.0 * kPi);
    if (tot.peak < opt.threshold * mean) {
        x.reason = "no texel reaches " + number(opt.threshold) + "x the mean luminance (the brightest is " +
                   number(tot.peak / mean) + "x)";
        return x;
    }
    const double max_radius = opt.max_radius_deg * kPi / 180.0;
    bool too_large = false;
    const std::vector<long long> region =
        growRegion(st, rgb, tot.brightest, opt.threshold * mean, 2.0 * max_radius + 2.0 * st.step(), too_large);
    if (too_large) {
        x.reason = "the region above " + number(opt.threshold) +
                   "x the mean luminance around the brightest texel "
                   "extends beyond " +
                   degrees(max_radius) + " degrees (not compact)";
        return x;
    }
    glm::dvec3 c(0.0);
    for (long long t : region) c += luminance(rgb + 3 * t) * st.geo(t).solid_angle * st.geo(t).dir;
    // Dilated by one texel, so that the texels the sun's rim covers only partly belong to it
    // (docs/sun.md#region); the fill is fitted to the texels around the dilated region.
    std::vector<long long> dilated = ringOf(st, rgb, region);
    dilated.insert(dilated.end(), region.begin(), region.end());
    std::sort(dilated.begin(), dilated.end());
    const PlaneFill fill = fitFill(st, rgb, ringOf(st, rgb, dilated), glm::normalize(c));
    x.texels = dilated;
    const std::vector<long long>& region_out = x.texels;
    x.excess.resize(3 * region_out.size());
    for (size_t k = 0; k < region_out.size(); ++k) {
        const long long t = region_out[k];
        const glm::dvec3 f = fill.at(st.geo(t).dir);
        for (int ch = 0; ch < 3; ++ch) split(rgb[3 * t + ch], f[ch], x.residual[3 * t + ch], x.excess[3 * k + ch]);
    }
    const Sun sun = measure(st, x, transform, tot.flux);
    if (sun.extent > max_radius) {
        x.reason = "the region above " + number(opt.threshold) + "x the mean luminance has a radius of " +
                   degrees(sun.extent) + " degrees, more than " + degrees(max_radius) + " (not compact)";
    } else if (sun.share < opt.min_share) {
        x.reason = "the compact region carries " + number(100.0 * sun.share) +
                   "% of the map's luminous flux, less than " + number(100.0 * opt.min_share) + "%";
    } else {
        x.sun = sun;
        return x;
    }
    x.residual.assign(rgb, rgb + 3 * st.count());
    x.texels.clear();
    x.excess.clear();
    return x;
}

double capCosineIntegral(double alpha, double beta) {
    // Snyder's closed form for a uniform spherical cap (docs/sun.md#irradiance-of-the-disc).
    const double sa = std::sin(alpha), s2 = sa * sa;
    if (beta <= kPi / 2 - alpha) return kPi * std::cos(beta) * s2;
    if (beta >= kPi / 2 + alpha) return 0.0;
    const double x = std::cos(alpha) / sa;                  // cot(alpha)
    const double y = -x * std::cos(beta) / std::sin(beta);  // -cot(alpha) cot(beta), in [-1, 1] here
    const double yc = std::clamp(y, -1.0, 1.0);
    const double z = std::sin(beta) * std::sqrt(std::max(0.0, 1.0 - yc * yc));
    return (std::cos(beta) * std::acos(yc) - x * z) * s2 + std::atan(z / x);
}

glm::dvec3 sunIrradiance(const Sun& sun, const glm::dvec3& n) {
    if (!(sun.angular_radius > 0.0)) return sun.illuminance * std::max(0.0, glm::dot(n, sun.to_sun));
    return sun.discRadiance() * capCosineIntegral(sun.angular_radius, angleBetween(n, sun.to_sun));
}

}  // namespace probe
