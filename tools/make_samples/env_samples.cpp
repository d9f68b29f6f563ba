// SPDX-License-Identifier: Apache-2.0
#include "env_samples.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>

#include <OpenImageIO/imageio.h>

#include <probe/image_io.h>

namespace probe::samples {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
// Our texel-centre direction must equal probe::texelGeometry's to rounding.
constexpr double kDirectionCheckTol = 1e-12;
// Sum of the leaves' solid angles vs the texel's exact solid angle (the area element on tiny
// cube sub-cells is accurate to ~1e-7 relative).
constexpr double kSolidAngleCheckTol = 1e-6;
// Cube sub-cells narrower than this (face coordinates in [-1, 1]) use the area element.
constexpr double kSmallCubeCell = 1e-3;
// Splits of a texel across the rim of a disk layout (see rasterise).
constexpr int kRimDepth = 4;
// Safety factor on the texel's angular radius when deciding whether an edge may cross it.
constexpr double kEdgeMargin = 1.25;

glm::dvec3 elevationAzimuth(double elevation_deg, double azimuth_deg) {
    // Elevation above the horizon (y), azimuth from +X toward +Z (the gltf lat-long phi).
    const double el = elevation_deg * kDeg, az = azimuth_deg * kDeg;
    return {std::cos(el) * std::cos(az), std::sin(el), std::cos(el) * std::sin(az)};
}

// One texel as a continuous map from (p, q) in [0,1]^2 to directions, with exact sub-cell
// solid angles.
struct Cell {
    enum class Kind { Empty, LatLong, Cube, Angular } kind = Kind::Empty;
    // LatLong: theta from +Y, phi as in the gltf convention.
    double theta0 = 0, theta1 = 0, phi0 = 0, phi1 = 0;
    // Cube: face and face coordinates (s, t) at p = 0 and p = 1 (s1 < s0 when rotated).
    int face = 0;
    double s0 = 0, s1 = 0, t0 = 0, t1 = 0;
    // Angular: the disk coordinates (a, b) = (2u - 1, 1 - 2v) at p = 0 and p = 1 (db1 < db0).
    double da0 = 0, da1 = 0, db0 = 0, db1 = 0;

    glm::dvec2 disk(double p, double q) const { return {da0 + p * (da1 - da0), db0 + q * (db1 - db0)}; }
    glm::dvec3 direction(double p, double q) const {
        if (kind == Kind::Angular) {  // envmap_layout.h: theta = pi r, centre +Z, rim -Z
            const glm::dvec2 ab = disk(p, q);
            const double r = glm::length(ab), theta = kPi * std::min(r, 1.0);
            if (r == 0.0) return {0.0, 0.0, 1.0};
            return {ab.x * std::sin(theta) / r, ab.y * std::sin(theta) / r, std::cos(theta)};
        }
        if (kind == Kind::LatLong) {
            const double theta = theta0 + q * (theta1 - theta0), phi = phi0 + p * (phi1 - phi0);
            return {std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
        }
        return cubeFaceDirection(face, s0 + p * (s1 - s0), t0 + q * (t1 - t0));
    }
    // Solid angle of the sub-rectangle [pa,pb] x [qa,qb]: exact for lat-long (cos ta - cos tb
    // written as a product of sines, which does not cancel); for cube cells the exact atan2
    // formula, or on sub-cells narrower than kSmallCubeCell (where that formula loses digits to
    // cancellation) the area element dA / (1 + a^2 + b^2)^(3/2) at the centre, whose relative
    // error O(h^2) is then below 1e-7.
    double solidAngle(double pa, double pb, double qa, double qb) const {
        if (kind == Kind::Angular) {
            // dω = sin θ dθ dφ = (π sin(π r) / r) dA in the disk, at the sub-cell's centre; 0
            // outside the disk (sub-cells across the rim are split, see crossesRim).
            const glm::dvec2 ab = disk(0.5 * (pa + pb), 0.5 * (qa + qb));
            const double r = glm::length(ab);
            if (r >= 1.0) return 0.0;
            const double area = std::abs((pb - pa) * (da1 - da0) * (qb - qa) * (db1 - db0));
            return area * (r == 0.0 ? kPi * kPi : kPi * std::sin(kPi * r) / r);
        }
        if (kind == Kind::LatLong) {
            const double ta = theta0 + qa * (theta1 - theta0), tb = theta0 + qb * (theta1 - theta0);
            return (pb - pa) * (phi1 - phi0) * 2.0 * std::sin(0.5 * (ta + tb)) * std::sin(0.5 * (tb - ta));
        }
        const double sa = s0 + pa * (s1 - s0), sb = s0 + pb * (s1 - s0);
        const double ta = t0 + qa * (t1 - t0), tb = t0 + qb * (t1 - t0);
        const double a0 = 2 * std::min(sa, sb) - 1, a1 = 2 * std::max(sa, sb) - 1;
        const double b0 = 2 * std::min(ta, tb) - 1, b1 = 2 * std::max(ta, tb) - 1;
        if (a1 - a0 < kSmallCubeCell || b1 - b0 < kSmallCubeCell) {
            const double a = 0.5 * (a0 + a1), b = 0.5 * (b0 + b1), r2 = 1.0 + a * a + b * b;
            return (a1 - a0) * (b1 - b0) / (r2 * std::sqrt(r2));
        }
        return cubeRectSolidAngle(a0, a1, b0, b1);
    }
};

// Face and orientation of each cross cell: {face, rotated 180 degrees}; face -1 = empty.
struct CrossCell {
    int face;
    bool rotated;
};

Result<Cell> cellFor(const EnvLayout& layout, int i, int j) {
    Cell c;
    const int w = layout.width, h = layout.height;
    if (layout.layout == Layout::LatLong && layout.convention == LatLongConvention::Gltf) {
        c.kind = Cell::Kind::LatLong;
        c.theta0 = kPi * j / h;
        c.theta1 = kPi * (j + 1) / h;
        c.phi0 = 2 * kPi * (static_cast<double>(i) / w - 0.5);
        c.phi1 = 2 * kPi * (static_cast<double>(i + 1) / w - 0.5);
        return c;
    }
    if (layout.layout == Layout::Angular) {
        c.kind = Cell::Kind::Angular;
        c.da0 = 2.0 * i / w - 1.0;
        c.da1 = 2.0 * (i + 1) / w - 1.0;
        c.db0 = 1.0 - 2.0 * j / h;
        c.db1 = 1.0 - 2.0 * (j + 1) / h;
        const double na = std::max({c.da0, 0.0, -c.da1}), nb = std::max({c.db1, 0.0, -c.db0});
        if (na * na + nb * nb >= 1.0) c.kind = Cell::Kind::Empty;  // wholly outside the disk
        return c;
    }
    const int f = cubeFaceSize(layout);
    if (f <= 0) return makeError(ErrorCode::InvalidArgument, "make_samples: unsupported layout");
    const int ci = i / f, cj = j / f, fi = i % f, fj = j % f;
    CrossCell cell{-1, false};
    switch (layout.layout) {
        case Layout::HCross: {
            static constexpr CrossCell kCells[3][4] = {{{-1, false}, {2, false}, {-1, false}, {-1, false}},
                                                       {{1, false}, {4, false}, {0, false}, {5, false}},
                                                       {{-1, false}, {3, false}, {-1, false}, {-1, false}}};
            cell = kCells[cj][ci];
            break;
        }
        case Layout::VCross: {
            static constexpr CrossCell kCells[4][3] = {{{-1, false}, {2, false}, {-1, false}},
                                                       {{1, false}, {4, false}, {0, false}},
                                                       {{-1, false}, {3, false}, {-1, false}},
                                                       {{-1, false}, {5, true}, {-1, false}}};
            cell = kCells[cj][ci];
            break;
        }
        case Layout::HStrip:
            cell = {ci, false};
            break;
        case Layout::VStrip:
            cell = {cj, false};
            break;
        default:
            return makeError(ErrorCode::InvalidArgument, "make_samples: unsupported layout");
    }
    if (cell.face < 0) return c;  // empty
    c.kind = Cell::Kind::Cube;
    c.face = cell.face;
    c.s0 = static_cast<double>(fi) / f;
    c.s1 = static_cast<double>(fi + 1) / f;
    c.t0 = static_cast<double>(fj) / f;
    c.t1 = static_cast<double>(fj + 1) / f;
    if (cell.rotated) {  // pixel (fi, fj) of the cell shows face texel (f-1-fi, f-1-fj)
        c.s0 = 1.0 - c.s0;
        c.s1 = 1.0 - c.s1;
        c.t0 = 1.0 - c.t0;
        c.t1 = 1.0 - c.t1;
    }
    return c;
}

// Angular radius of the sub-rectangle [pa,pb] x [qa,qb] of a cell around `centre` (max over its
// corners and edge midpoints).
double angularRadius(const Cell& c, const glm::dvec3& centre, double pa, double pb, double qa, double qb) {
    double r = 0.0;
    for (double p : {pa, 0.5 * (pa + pb), pb}) {
        for (double q : {qa, 0.5 * (qa + qb), qb}) {
            const double dot = std::clamp(glm::dot(centre, glm::normalize(c.direction(p, q))), -1.0, 1.0);
            r = std::max(r, std::acos(dot));
        }
    }
    return r;
}

// True if a radiance discontinuity (a cap rim, or the horizon when ground != horizon) may cross
// a cell of angular radius `radius` around `centre`.
bool nearEdge(const Environment& env, const glm::dvec3& centre, double radius) {
    const double reach = kEdgeMargin * radius + 1e-9;
    auto crosses = [&](const glm::dvec3& axis, double half_angle) {
        const double angle = std::acos(std::clamp(glm::dot(centre, axis), -1.0, 1.0));
        return std::abs(angle - half_angle) <= reach;
    };
    if (env.ground != env.horizon && crosses({0.0, 1.0, 0.0}, kPi / 2)) return true;
    for (const Cap& cap : env.caps) {
        if (crosses(cap.centre, cap.half_angle_rad)) return true;
    }
    return false;
}

// The mean solid angle of a texel of a disk layout, 4π over the π (w/2)^2 texels of the disk.
double meanDiskTexelSolidAngle(const EnvLayout& layout) { return 16.0 / (double(layout.width) * layout.width); }

// True if the rim of an angular map's disk (r = 1) passes through the sub-rectangle.
bool crossesRim(const Cell& c, double pa, double pb, double qa, double qb) {
    if (c.kind != Cell::Kind::Angular) return false;
    const glm::dvec2 lo = c.disk(pa, qb), hi = c.disk(pb, qa);                        // a grows with p, b falls with q
    const double ax = std::clamp(0.0, lo.x, hi.x), bx = std::clamp(0.0, lo.y, hi.y);  // nearest point to 0
    const double far_a = std::max(std::abs(lo.x), std::abs(hi.x)), far_b = std::max(std::abs(lo.y), std::abs(hi.y));
    return std::hypot(ax, bx) < 1.0 && std::hypot(far_a, far_b) > 1.0;
}

// splitmix64 of the texel index, mapped to [-1, 1).
double texelHash(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    x ^= x >> 31;
    return static_cast<double>(x >> 11) * 0x1.0p-52 - 1.0;
}

// Adds the integral of radiance over the sub-rectangle [pa,pb] x [qa,qb] of `cell` to `sum` and
// its solid angle to `weight`, splitting 2x2 (up to `depth` times) where an edge may cross it.
void integrate(const Environment& env, const Cell& cell, double pa, double pb, double qa, double qb, int depth,
               glm::dvec3& sum, double& weight) {
    const double pm = 0.5 * (pa + pb), qm = 0.5 * (qa + qb);
    const glm::dvec3 centre = glm::normalize(cell.direction(pm, qm));
    if (depth > 0 &&
        (crossesRim(cell, pa, pb, qa, qb) || nearEdge(env, centre, angularRadius(cell, centre, pa, pb, qa, qb)))) {
        integrate(env, cell, pa, pm, qa, qm, depth - 1, sum, weight);
        integrate(env, cell, pm, pb, qa, qm, depth - 1, sum, weight);
        integrate(env, cell, pa, pm, qm, qb, depth - 1, sum, weight);
        integrate(env, cell, pm, pb, qm, qb, depth - 1, sum, weight);
        return;
    }
    const double w = cell.solidAngle(pa, pb, qa, qb);
    sum += w * env.radiance(centre);
    weight += w;
}

}  // namespace

glm::dvec3 Environment::radiance(const glm::dvec3& d) const {
    glm::dvec3 l = d.y >= 0.0 ? horizon + (zenith - horizon) * d.y : ground;
    for (const Cap& cap : caps) {
        if (glm::dot(d, cap.centre) >= std::cos(cap.half_angle_rad)) l += cap.radiance;
    }
    return l;
}

glm::dvec3 skySunDirection() { return elevationAzimuth(35.0, 20.0); }

Environment skySun() {
    Environment env;
    env.horizon = {0.8, 0.9, 1.0};
    env.zenith = {0.2, 0.4, 1.0};
    env.ground = {0.1, 0.09, 0.08};
    env.caps.push_back(Cap{skySunDirection(), 1.0 * kDeg, {10000.0, 9500.0, 8500.0}});
    return env;
}

Environment studio() {
    Environment env;
    env.horizon = env.zenith = env.ground = {0.02, 0.02, 0.02};
    env.caps.push_back(Cap{elevationAzimuth(30.0, -45.0), 12.0 * kDeg, {40.0, 32.0, 24.0}});  // warm key
    env.caps.push_back(Cap{elevationAzimuth(15.0, 160.0), 20.0 * kDeg, {6.0, 9.0, 14.0}});    // cool fill
    return env;
}

Environment furnace() {
    Environment env;
    env.horizon = env.zenith = env.ground = {1.0, 1.0, 1.0};
    return env;
}

Result<std::vector<float>> rasterise(const Environment& env, const EnvLayout& layout, const Sampling& sampling,
                                     const ExecOptions& exec) {
    if (Status s = validateLayout(layout); !s) return s.error();
    const int w = layout.width, h = layout.height;
    std::vector<float> rgb(static_cast<size_t>(w) * h * 3, 0.0f);
    std::atomic<bool> failed{false};
    std::string failure;  // written once, by the thread that flips `failed`

    parallelFor(exec, h, [&](long long row) {
        const int j = static_cast<int>(row);
        for (int i = 0; i < w && !failed; ++i) {
            auto cell = cellFor(layout, i, j);
            const TexelGeometry geo = texelGeometry(layout, 0, i, j);
            if (!cell.ok() || cell->kind == Cell::Kind::Empty) {
                if (!cell.ok() || geo.solid_angle != 0.0) {
                    if (!failed.exchange(true)) failure = "cell/texelGeometry mismatch (empty cell) at texel";
                }
                continue;
            }
            // The library's mapping is the reference: our continuous cell must agree with it (a
            // texel across the rim of a disk layout has its direction at the centroid of its
            // part inside the disk instead: its solid angle is checked below).
            const glm::dvec3 centre = cell->direction(0.5, 0.5);
            if (!crossesRim(*cell, 0.0, 1.0, 0.0, 1.0) && glm::length(centre - geo.dir) > kDirectionCheckTol) {
                if (!failed.exchange(true)) {
                    failure = "texel (" + std::to_string(i) + ", " + std::to_string(j) +
                              ") centre direction disagrees with probe::texelGeometry";
                }
                continue;
            }
            // Refine only texels an edge may cross (a sub-cell of a texel no edge reaches is never
            // crossed either); this keeps the cost of the large benchmark maps linear in texels.
            // A texel across a disk's rim spans a large angle near the rim's single direction (-Z),
            // so every edge test says "near": it is split to 1/16 of a texel only.
            const bool rim = crossesRim(*cell, 0.0, 1.0, 0.0, 1.0);
            const int depth = rim ? std::min(sampling.depth, kRimDepth)
                              : nearEdge(env, centre, angularRadius(*cell, centre, 0.0, 1.0, 0.0, 1.0)) ? sampling.depth
                                                                                                        : 0;
            const int n = sampling.base;
            glm::dvec3 sum(0.0);
            double weight = 0.0;
            for (int b = 0; b < n; ++b) {
                const double qa = static_cast<double>(b) / n, qb = static_cast<double>(b + 1) / n;
                for (int a = 0; a < n; ++a) {
                    const double pa = static_cast<double>(a) / n, pb = static_cast<double>(a + 1) / n;
                    integrate(env, *cell, pa, pb, qa, qb, depth, sum, weight);
                }
            }
            // On a disk layout dω/dA = π sin(π r)/r falls to 0 at the rim, where a texel may also
            // hold a sliver of the disk only (and the sub-cells the rim cuts are counted whole or
            // not at all): the error is bounded against the mean solid angle of a texel of the
            // map there, so that the map's total stays within 1e-6 of 4π.
            const double scale = cell->kind == Cell::Kind::Angular ? meanDiskTexelSolidAngle(layout) : geo.solid_angle;
            if (std::abs(weight - geo.solid_angle) > kSolidAngleCheckTol * scale) {
                if (!failed.exchange(true)) {
                    failure = "texel (" + std::to_string(i) + ", " + std::to_string(j) +
                              ") solid angle disagrees with probe::texelGeometry";
                }
                continue;
            }
            glm::dvec3 avg = sum / weight;
            if (sampling.noise > 0.0) avg *= 1.0 + sampling.noise * texelHash(static_cast<std::uint64_t>(j) * w + i);
            float* out = &rgb[(static_cast<size_t>(j) * w + i) * 3];
            out[0] = static_cast<float>(avg.x);
            out[1] = static_cast<float>(avg.y);
            out[2] = static_cast<float>(avg.z);
        }
    });
    if (failed) return makeError(ErrorCode::InvalidArgument, "make_samples: " + failure);
    return rgb;
}

Status writeEnvExr(const std::string& path, const EnvLayout& layout, const std::vector<float>& rgb) {
    ExrImage img;
    img.width = layout.width;
    img.height = layout.height;
    img.channel_names = {"R", "G", "B"};
    const size_t n = static_cast<size_t>(layout.width) * layout.height;
    img.data.assign(3, std::vector<float>(n));
    for (size_t p = 0; p < n; ++p) {
        for (int c = 0; c < 3; ++c) img.data[c][p] = rgb[p * 3 + c];
    }
    img.string_attributes["probe:layout"] = std::string(layoutName(layout.layout));
    img.string_attributes["probe:latlongConvention"] = std::string(conventionName(layout.convention));
    return writeExrAtomic(path, img);
}

Status writeEnvHdr(const std::string& path, int width, int height, const std::vector<float>& rgb) {
    namespace fs = std::filesystem;
    // Temporary beside the target, with an .hdr extension so OpenImageIO picks the writer.
    std::random_device rd;
    char suffix[32];
    std::snprintf(suffix, sizeof suffix, ".%08x.tmp.hdr", static_cast<unsigned>(rd()));
    const std::string tmp = path + suffix;
    auto fail = [&](const std::string& what) {
        std::error_code ec;
        fs::remove(tmp, ec);
        return makeError(ErrorCode::OutputFailed, what, path);
    };
    auto out = OIIO::ImageOutput::create(tmp);
    if (!out) return fail("cannot create a Radiance writer: " + OIIO::geterror());
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::FLOAT);
    if (!out->open(tmp, spec)) return fail("cannot open for writing: " + out->geterror());
    if (!out->write_image(OIIO::TypeDesc::FLOAT, rgb.data())) return fail("write failed: " + out->geterror());
    if (!out->close()) return fail("close failed: " + out->geterror());
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) return fail("cannot rename the temporary into place: " + ec.message());
    return {};
}

}  // namespace probe::samples
