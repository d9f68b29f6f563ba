// SPDX-License-Identifier: Apache-2.0
// Environment-map layouts (docs/conventions.md#environment-map-layouts): texel <-> direction, exact texel solid angles,
// frame adjustments and auto-detection.
//
// Solid angles:
//   - gltf lat-long: row band dphi (cos theta0 - cos theta1);
//   - openexr lat-long: the border-sampled cell around each sample, clipped to the sphere;
//   - cube faces: the area-element primitive A(x, y) = atan2(xy, sqrt(x^2 + y^2 + 1)) evaluated at
//     the four corners of the texel on the face plane (the classic result used by cmft/Filament);
//   - mirror ball: dOmega = 4 dA on the unit disk (the reflection map is area-uniform), so
//     Omega = 4 area(texel ∩ disk);
//   - angular (Debevec): theta = pi r, so dOmega = pi sin(pi r)/r dA; interior texels by a 2-D
//     Gauss-Legendre rule (the integrand is analytic in (a, b)), rim texels by a polar 1-D
//     quadrature split at every corner and circle crossing so that each piece is smooth.
#include <probe/envmap_layout.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "core/quadrature_impl.h"

namespace probe {

namespace {

constexpr double kPi = std::numbers::pi;

struct NamedLayout {
    Layout layout;
    std::string_view name;
};
constexpr std::array<NamedLayout, 10> kLayoutNames = {{
    {Layout::LatLong, "latlong"},
    {Layout::HCross, "hcross"},
    {Layout::VCross, "vcross"},
    {Layout::HStrip, "hstrip"},
    {Layout::VStrip, "vstrip"},
    {Layout::Cube3x2, "cube3x2"},
    {Layout::Faces, "faces"},
    {Layout::ExrCube, "exrcube"},
    {Layout::Angular, "angular"},
    {Layout::MirrorBall, "mirrorball"},
}};

bool isGlCube(Layout l) {
    return l == Layout::HCross || l == Layout::VCross || l == Layout::HStrip || l == Layout::VStrip ||
           l == Layout::Cube3x2 || l == Layout::Faces;
}

// Cell (column, row) of each face in the crosses and the 3x2 layout; -1 = absent.
struct CubeCell {
    int col, row;
    bool rot180;
};
constexpr std::array<CubeCell, 6> kHCross = {
    {{2, 1, false}, {0, 1, false}, {1, 0, false}, {1, 2, false}, {1, 1, false}, {3, 1, false}}};
constexpr std::array<CubeCell, 6> kVCross = {
    {{2, 1, false}, {0, 1, false}, {1, 0, false}, {1, 2, false}, {1, 1, false}, {1, 3, true}}};
constexpr std::array<CubeCell, 6> kCube3x2 = {
    {{0, 0, false}, {1, 0, false}, {2, 0, false}, {0, 1, false}, {1, 1, false}, {2, 1, false}}};

// Maps pixel (i, j) of a GL cube layout to (face, i_face, j_face); false for unused cells.
bool glCubeTexel(const EnvLayout& env, int image, int i, int j, int& face, int& fi, int& fj) {
    const int n = cubeFaceSize(env);
    const int col = i / n, row = j / n;
    fi = i % n;
    fj = j % n;
    switch (env.layout) {
        case Layout::Faces:
            face = image;
            return true;
        case Layout::HStrip:
            face = col;
            return true;
        case Layout::VStrip:
            face = row;
            return true;
        default:
            break;
    }
    const auto& cells = env.layout == Layout::HCross ? kHCross : env.layout == Layout::VCross ? kVCross : kCube3x2;
    for (int f = 0; f < 6; ++f) {
        if (cells[f].col == col && cells[f].row == row) {
            face = f;
            if (cells[f].rot180) {
                fi = n - 1 - fi;
                fj = n - 1 - fj;
            }
            return true;
        }
    }
    return false;
}

// OpenEXR's cube-map faces (Imf::CubeMapFace, same order and values).
enum ExrCubeFace { kExrPosX = 0, kExrNegX, kExrPosY, kExrNegY, kExrPosZ, kExrNegZ };

// Imf::CubeMap::sizeOfFace for a data window at (0, 0): min(width, height / 6).
int exrCubeFaceSize(const EnvLayout& env) { return std::min(env.width, env.height / 6); }

// Imf::CubeMap::pixelPosition's formula (OpenEXR ImfEnvmap.cpp), evaluated in double: face
// position `pif` -> pixel of the strip. Face f occupies rows [f n, f n + n - 1], columns
// [0, n - 1]; each face is mirrored/transposed as the library stores it (docs/conventions.md;
// envmap_layout_test checks every face against the library).
glm::dvec2 exrCubePixelPosition(int face, int n, glm::dvec2 pif) {
    const double min_x = 0.0, max_x = n - 1.0, min_y = double(face) * n, max_y = min_y + n - 1.0;
    switch (face) {
        case kExrPosX:
            return {min_x + pif.y, max_y - pif.x};
        case kExrNegX:
            return {max_x - pif.y, max_y - pif.x};
        case kExrPosY:
            return {min_x + pif.x, max_y - pif.y};
        case kExrNegY:
            return {min_x + pif.x, min_y + pif.y};
        case kExrPosZ:
            return {max_x - pif.x, max_y - pif.y};
        default:
            return {min_x + pif.x, max_y - pif.y};  // kExrNegZ
    }
}

// OpenEXR cube strip: pixel (i, j) -> face and position in face, by inverting the (affine,
// axis-aligned) pixel position above.
void exrCubeTexel(const EnvLayout& env, int i, int j, int& face, glm::dvec2& pif) {
    const int n = env.width;
    face = std::clamp(j / n, 0, 5);
    const int sof = exrCubeFaceSize(env);
    const glm::dvec2 p00 = exrCubePixelPosition(face, sof, {0, 0});
    const glm::dvec2 p10 = exrCubePixelPosition(face, sof, {1, 0});
    const glm::dvec2 p01 = exrCubePixelPosition(face, sof, {0, 1});
    // pixel = p00 + px (p10 - p00) + py (p01 - p00); the 2x2 matrix has entries in {-1, 0, 1}.
    const double ax = p10.x - p00.x, bx = p01.x - p00.x;
    const double ay = p10.y - p00.y, by = p01.y - p00.y;
    const double det = ax * by - bx * ay;
    const double dx = i - p00.x, dy = j - p00.y;
    pif.x = (dx * by - bx * dy) / det;
    pif.y = (ax * dy - dx * ay) / det;
}

// ---------------------------------------------------------------------------------------------
// Disk layouts (angular, mirror ball): integrals over texel ∩ unit disk.

struct DiskIntegrals {
    double area = 0.0;          // of texel ∩ disk
    double mx = 0.0, my = 0.0;  // first moments
    double angular = 0.0;       // ∫ pi sin(pi r)/r dA
};

// Ray r (cos psi, sin psi), r >= 0, against the box [a0,a1]x[b0,b1]: the interval of r inside.
bool rayBox(double c, double s, double a0, double a1, double b0, double b1, double& r0, double& r1) {
    r0 = 0.0;
    r1 = 1e300;
    auto slab = [&](double dirc, double lo, double hi) {
        if (std::abs(dirc) < 1e-300) return lo <= 0.0 && 0.0 <= hi;
        double t0 = lo / dirc, t1 = hi / dirc;
        if (t0 > t1) std::swap(t0, t1);
        r0 = std::max(r0, t0);
        r1 = std::min(r1, t1);
        return true;
    };
    if (!slab(c, a0, a1) || !slab(s, b0, b1)) return false;
    return r1 > r0;
}

// Polar integration about the disk centre over texel ∩ disk, split at every corner angle and
// every crossing of the unit circle with an edge so that each piece is smooth.
DiskIntegrals diskPolar(double a0, double a1, double b0, double b1) {
    std::vector<double> cuts = {0.0, 2.0 * kPi};
    auto addAngle = [&](double x, double y) {
        if (x == 0.0 && y == 0.0) return;
        double psi = std::atan2(y, x);
        if (psi < 0) psi += 2.0 * kPi;
        cuts.push_back(psi);
    };
    addAngle(a0, b0), addAngle(a1, b0), addAngle(a0, b1), addAngle(a1, b1);
    // Circle crossings of the four edges.
    for (double a : {a0, a1}) {
        if (std::abs(a) <= 1.0) {
            double h = std::sqrt(1.0 - a * a);
            for (double b : {-h, h})
                if (b >= b0 && b <= b1) addAngle(a, b);
        }
    }
    for (double b : {b0, b1}) {
        if (std::abs(b) <= 1.0) {
            double h = std::sqrt(1.0 - b * b);
            for (double a : {-h, h})
                if (a >= a0 && a <= a1) addAngle(a, b);
        }
    }
    std::sort(cuts.begin(), cuts.end());
    const auto& gl = gaussLegendre(16);
    DiskIntegrals out;
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
        const double p0 = cuts[k], p1 = cuts[k + 1];
        if (p1 - p0 < 1e-15) continue;
        double r0, r1;
        const double pm = 0.5 * (p0 + p1);
        if (!rayBox(std::cos(pm), std::sin(pm), a0, a1, b0, b1, r0, r1) || r0 >= 1.0) continue;
        const double half = 0.5 * (p1 - p0);
        for (size_t q = 0; q < gl.x.size(); ++q) {
            const double psi = pm + half * gl.x[q];
            const double w = half * gl.w[q];
            const double c = std::cos(psi), s = std::sin(psi);
            if (!rayBox(c, s, a0, a1, b0, b1, r0, r1)) continue;
            r1 = std::min(r1, 1.0);
            if (r1 <= r0) continue;
            out.area += w * 0.5 * (r1 * r1 - r0 * r0);
            const double m3 = (r1 * r1 * r1 - r0 * r0 * r0) / 3.0;
            out.mx += w * c * m3;
            out.my += w * s * m3;
            out.angular += w * (std::cos(kPi * r0) - std::cos(kPi * r1));
        }
    }
    return out;
}

// ∫ pi sin(pi r)/r dA over a texel that lies entirely inside the disk (analytic integrand).
double angularInterior(double a0, double a1, double b0, double b1, int n_nodes) {
    const auto& gl = gaussLegendre(n_nodes);
    const double ha = 0.5 * (a1 - a0), ca = 0.5 * (a1 + a0);
    const double hb = 0.5 * (b1 - b0), cb = 0.5 * (b1 + b0);
    double sum = 0.0;
    for (size_t p = 0; p < gl.x.size(); ++p) {
        const double a = ca + ha * gl.x[p];
        double row = 0.0;
        for (size_t q = 0; q < gl.x.size(); ++q) {
            const double b = cb + hb * gl.x[q];
            const double r = std::sqrt(a * a + b * b);
            row += gl.w[q] * (r < 1e-8 ? kPi * kPi * (1.0 - kPi * kPi * r * r / 6.0) : kPi * std::sin(kPi * r) / r);
        }
        sum += gl.w[p] * row;
    }
    return sum * ha * hb;
}

glm::dvec3 angularDirection(double a, double b) {
    const double r = std::sqrt(a * a + b * b);
    if (r < 1e-300) return {0.0, 0.0, 1.0};
    const double th = kPi * std::min(r, 1.0);
    const double s = std::sin(th) / r;
    return glm::normalize(glm::dvec3(a * s, b * s, std::cos(th)));
}

glm::dvec3 mirrorBallDirection(double a, double b) {
    const double r2 = std::min(a * a + b * b, 1.0);
    const double nz = std::sqrt(1.0 - r2);
    return glm::normalize(glm::dvec3(2.0 * nz * a, 2.0 * nz * b, 2.0 * nz * nz - 1.0));
}

TexelGeometry diskTexel(const EnvLayout& env, int i, int j) {
    const int n = env.width;
    const double a0 = 2.0 * i / n - 1.0, a1 = 2.0 * (i + 1) / n - 1.0;
    const double b0 = 1.0 - 2.0 * (j + 1) / n, b1 = 1.0 - 2.0 * j / n;
    // Nearest and farthest points of the texel from the centre.
    const double nx = std::max({a0, 0.0, -a1}), ny = std::max({b0, 0.0, -b1});
    const double fx = std::max(std::abs(a0), std::abs(a1)), fy = std::max(std::abs(b0), std::abs(b1));
    TexelGeometry g;
    if (nx * nx + ny * ny >= 1.0) return g;  // outside the disk: weight 0
    const bool interior = fx * fx + fy * fy <= 1.0;
    const bool mirror = env.layout == Layout::MirrorBall;
    double a = 0.5 * (a0 + a1), b = 0.5 * (b0 + b1);
    if (interior) {
        if (mirror) {
            g.solid_angle = 4.0 * (a1 - a0) * (b1 - b0);
        } else {
            const int nodes = n >= 256 ? 3 : n >= 64 ? 4 : n >= 8 ? 8 : 16;
            g.solid_angle = angularInterior(a0, a1, b0, b1, nodes);
        }
    } else {
        const DiskIntegrals d = diskPolar(a0, a1, b0, b1);
        if (d.area <= 0.0) return g;
        g.solid_angle = mirror ? 4.0 * d.area : d.angular;
        a = d.mx / d.area;
        b = d.my / d.area;
    }
    g.dir = mirror ? mirrorBallDirection(a, b) : angularDirection(a, b);
    return g;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string_view layoutName(Layout layout) {
    for (const auto& n : kLayoutNames)
        if (n.layout == layout) return n.name;
    return "unknown";
}

std::optional<Layout> parseLayout(std::string_view name) {
    for (const auto& n : kLayoutNames)
        if (n.name == name) return n.layout;
    return std::nullopt;
}

std::string_view conventionName(LatLongConvention c) { return c == LatLongConvention::Gltf ? "gltf" : "openexr"; }

std::optional<LatLongConvention> parseConvention(std::string_view name) {
    if (name == "gltf") return LatLongConvention::Gltf;
    if (name == "openexr") return LatLongConvention::OpenExr;
    return std::nullopt;
}

int cubeFaceSize(const EnvLayout& env) {
    switch (env.layout) {
        case Layout::HCross:
            return env.width / 4;
        case Layout::VCross:
            return env.width / 3;
        case Layout::HStrip:
            return env.height;
        case Layout::VStrip:
            return env.width;
        case Layout::Cube3x2:
            return env.width / 3;
        case Layout::Faces:
            return env.width;
        case Layout::ExrCube:
            return env.width;
        default:
            return 0;
    }
}

Status validateLayout(const EnvLayout& env) {
    const long long w = env.width, h = env.height;
    auto bad = [&](const char* expected) {
        return makeError(ErrorCode::InputInvalid, std::string("image is ") + std::to_string(w) + "x" +
                                                      std::to_string(h) + " but layout " +
                                                      std::string(layoutName(env.layout)) + " needs " + expected);
    };
    if (w <= 0 || h <= 0) return makeError(ErrorCode::InputInvalid, "image has zero size");
    switch (env.layout) {
        case Layout::LatLong:
            return w == 2 * h ? Status() : bad("width = 2 x height");
        case Layout::HCross:
            return (w % 4 == 0 && 3 * w == 4 * h) ? Status()
                                                  : bad("a 4:3 image of square faces (width = 4N, height = 3N)");
        case Layout::VCross:
            return (w % 3 == 0 && 4 * w == 3 * h) ? Status()
                                                  : bad("a 3:4 image of square faces (width = 3N, height = 4N)");
        case Layout::HStrip:
            return w == 6 * h ? Status() : bad("a 6:1 strip (width = 6 x height)");
        case Layout::VStrip:
            return h == 6 * w ? Status() : bad("a 1:6 strip (height = 6 x width)");
        case Layout::Cube3x2:
            return (w % 3 == 0 && 2 * w == 3 * h) ? Status() : bad("a 3:2 image of square faces");
        case Layout::Faces:
            return w == h ? Status() : bad("square faces");
        case Layout::ExrCube:
            return h == 6 * w ? Status() : bad("a 1:6 OpenEXR cube strip (height = 6 x width)");
        case Layout::Angular:
        case Layout::MirrorBall:
            return w == h ? Status() : bad("a square image");
    }
    return bad("a known layout");
}

glm::dvec3 cubeFaceDirection(int face, double s, double t) {
    const double a = 2.0 * s - 1.0, b = 2.0 * t - 1.0;
    glm::dvec3 v;
    switch (face) {
        case 0:
            v = {1.0, -b, -a};
            break;
        case 1:
            v = {-1.0, -b, a};
            break;
        case 2:
            v = {a, 1.0, b};
            break;
        case 3:
            v = {a, -1.0, -b};
            break;
        case 4:
            v = {a, -b, 1.0};
            break;
        default:
            v = {-a, -b, -1.0};
            break;
    }
    return glm::normalize(v);
}

void cubeFaceCoords(const glm::dvec3& d, int& face, double& s, double& t) {
    const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
    double a, b;
    if (ax >= ay && ax >= az) {
        if (d.x >= 0)
            face = 0, a = -d.z / ax, b = -d.y / ax;
        else
            face = 1, a = d.z / ax, b = -d.y / ax;
    } else if (ay >= az) {
        if (d.y >= 0)
            face = 2, a = d.x / ay, b = d.z / ay;
        else
            face = 3, a = d.x / ay, b = -d.z / ay;
    } else {
        if (d.z >= 0)
            face = 4, a = d.x / az, b = -d.y / az;
        else
            face = 5, a = -d.x / az, b = -d.y / az;
    }
    s = 0.5 * (a + 1.0);
    t = 0.5 * (b + 1.0);
}

double cubeRectSolidAngle(double a0, double a1, double b0, double b1) {
    auto A = [](double x, double y) { return std::atan2(x * y, std::sqrt(x * x + y * y + 1.0)); };
    return A(a1, b1) - A(a0, b1) - A(a1, b0) + A(a0, b0);
}

TexelGeometry texelGeometry(const EnvLayout& env, int image, int i, int j) {
    TexelGeometry g;
    if (env.layout == Layout::LatLong) {
        const double w = env.width, h = env.height;
        if (env.convention == LatLongConvention::Gltf) {
            const double theta = kPi * (j + 0.5) / h, phi = 2.0 * kPi * ((i + 0.5) / w - 0.5);
            g.dir = glm::dvec3(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
            // cos t0 - cos t1 = 2 sin((t0 + t1)/2) sin((t1 - t0)/2): no cancellation near the poles.
            g.solid_angle = (2.0 * kPi / w) * 2.0 * std::sin(kPi * (j + 0.5) / h) * std::sin(0.5 * kPi / h);
        } else {
            // Imf::LatLongMap::direction's formula, evaluated in double (the library works in
            // float; envmap_layout_test checks every texel against the library call).
            const double lat = env.height > 1 ? -kPi * (double(j) / (h - 1.0) - 0.5) : 0.0;
            const double lon = env.width > 1 ? -2.0 * kPi * (double(i) / (w - 1.0) - 0.5) : 0.0;
            g.dir = glm::dvec3(std::sin(lon) * std::cos(lat), std::sin(lat), std::cos(lon) * std::cos(lat));
            // Longitude: interior cells 2 pi/(W-1), the first and last columns half cells.
            double dlon = 2.0 * kPi;
            if (env.width > 1) dlon = (i == 0 || i == env.width - 1 ? 1.0 : 2.0) * kPi / (w - 1.0);
            double lat_hi = 0.5 * kPi, lat_lo = -0.5 * kPi;
            if (env.height > 1) {
                const double half = 0.5 * kPi / (h - 1.0);
                lat_hi = j == 0 ? 0.5 * kPi : lat + half;
                lat_lo = j == env.height - 1 ? -0.5 * kPi : lat - half;
            }
            // sin(hi) - sin(lo) = 2 cos((hi + lo)/2) sin((hi - lo)/2): no cancellation.
            g.solid_angle = dlon * 2.0 * std::cos(0.5 * (lat_hi + lat_lo)) * std::sin(0.5 * (lat_hi - lat_lo));
        }
        return g;
    }
    if (isGlCube(env.layout)) {
        int face, fi, fj;
        if (!glCubeTexel(env, image, i, j, face, fi, fj)) return g;
        const int n = cubeFaceSize(env);
        g.dir = cubeFaceDirection(face, (fi + 0.5) / n, (fj + 0.5) / n);
        g.solid_angle = cubeRectSolidAngle(2.0 * fi / n - 1.0, 2.0 * (fi + 1) / n - 1.0, 2.0 * fj / n - 1.0,
                                           2.0 * (fj + 1) / n - 1.0);
        return g;
    }
    if (env.layout == Layout::ExrCube) {
        int face;
        glm::dvec2 pif;
        exrCubeTexel(env, i, j, face, pif);
        // Imf::CubeMap::direction's formula in double (checked against the library in tests).
        const int n = env.width;
        const double px = n > 1 ? 2.0 * pif.x / (n - 1) - 1.0 : 0.0, py = n > 1 ? 2.0 * pif.y / (n - 1) - 1.0 : 0.0;
        glm::dvec3 v;
        switch (face) {
            case kExrPosX:
                v = {1.0, px, py};
                break;
            case kExrNegX:
                v = {-1.0, px, py};
                break;
            case kExrPosY:
                v = {px, 1.0, py};
                break;
            case kExrNegY:
                v = {px, -1.0, py};
                break;
            case kExrPosZ:
                v = {px, py, 1.0};
                break;
            default:
                v = {px, py, -1.0};
                break;
        }
        g.dir = glm::normalize(v);
        if (n == 1) {
            g.solid_angle = cubeRectSolidAngle(-1, 1, -1, 1);
        } else {
            // Border sampling: sample k sits at 2k/(n-1) - 1; its cell extends 1/(n-1) each way.
            auto lo = [&](double k) { return std::max(-1.0, 2.0 * k / (n - 1) - 1.0 - 1.0 / (n - 1)); };
            auto hi = [&](double k) { return std::min(1.0, 2.0 * k / (n - 1) - 1.0 + 1.0 / (n - 1)); };
            const double kx = std::round(pif.x), ky = std::round(pif.y);
            g.solid_angle = cubeRectSolidAngle(lo(kx), hi(kx), lo(ky), hi(ky));
        }
        return g;
    }
    return diskTexel(env, i, j);
}

TexelGeometryTable::TexelGeometryTable(const EnvLayout& env) : m_env(env) {
    if (!isGlCube(env.layout)) return;
    const int n = m_n = cubeFaceSize(env);
    m_cube_solid_angle.resize(size_t(n) * n);
    for (int fj = 0; fj < n; ++fj)
        for (int fi = 0; fi < n; ++fi)  // the expression of texelGeometry, so the same bits
            m_cube_solid_angle[size_t(fj) * n + fi] = cubeRectSolidAngle(2.0 * fi / n - 1.0, 2.0 * (fi + 1) / n - 1.0,
                                                                         2.0 * fj / n - 1.0, 2.0 * (fj + 1) / n - 1.0);
}

TexelGeometry TexelGeometryTable::operator()(int image, int i, int j) const {
    if (m_cube_solid_angle.empty()) return texelGeometry(m_env, image, i, j);
    TexelGeometry g;
    int face, fi, fj;
    if (!glCubeTexel(m_env, image, i, j, face, fi, fj)) return g;
    const int n = m_n;
    g.dir = cubeFaceDirection(face, (fi + 0.5) / n, (fj + 0.5) / n);
    g.solid_angle = m_cube_solid_angle[size_t(fj) * n + fi];
    return g;
}

bool directionToPixel(const EnvLayout& env, const glm::dvec3& dir, int& image, double& x, double& y) {
    const glm::dvec3 d = glm::normalize(dir);
    image = 0;
    if (env.layout == Layout::LatLong) {
        if (env.convention == LatLongConvention::Gltf) {
            const double theta = std::acos(std::clamp(d.y, -1.0, 1.0));
            const double phi = std::atan2(d.z, d.x);
            x = (phi / (2.0 * kPi) + 0.5) * env.width;
            y = theta / kPi * env.height;
        } else {
            // Imf::LatLongMap::pixelPosition's formula (ImfEnvmap.cpp) in double: latitude from
            // acos of the horizontal length near the poles (better conditioned), else asin;
            // longitude atan2(x, z), 0 on the axis; then x = W-1 at longitude -pi, y = H-1 at
            // latitude -pi/2 (|d| = 1 here).
            const double r = std::hypot(d.z, d.x);
            const double lat = r < std::abs(d.y) ? std::acos(std::min(r, 1.0)) * (d.y > 0 ? 1.0 : -1.0)
                                                 : std::asin(std::clamp(d.y, -1.0, 1.0));
            const double lon = (d.z == 0 && d.x == 0) ? 0.0 : std::atan2(d.x, d.z);
            x = (lon / (-2.0 * kPi) + 0.5) * (env.width - 1.0) + 0.5;
            y = (lat / -kPi + 0.5) * (env.height - 1.0) + 0.5;
        }
        return true;
    }
    if (isGlCube(env.layout)) {
        int face;
        double s, t;
        cubeFaceCoords(d, face, s, t);
        const int n = cubeFaceSize(env);
        double fx = s * n, fy = t * n;
        int col = 0, row = 0;
        switch (env.layout) {
            case Layout::Faces:
                image = face;
                break;
            case Layout::HStrip:
                col = face;
                break;
            case Layout::VStrip:
                row = face;
                break;
            default: {
                const auto& cells = env.layout == Layout::HCross   ? kHCross
                                    : env.layout == Layout::VCross ? kVCross
                                                                   : kCube3x2;
                col = cells[face].col;
                row = cells[face].row;
                if (cells[face].rot180) fx = n - fx, fy = n - fy;
            }
        }
        x = col * n + fx;
        y = row * n + fy;
        return true;
    }
    if (env.layout == Layout::ExrCube) {
        // Imf::CubeMap::faceAndPixelPosition's formula (ImfEnvmap.cpp) in double: the major axis
        // picks the face (ties: x before y before z), the other two coordinates over it map
        // [-1, 1] to [0, n - 1]; then the pixel position above.
        const int sof = exrCubeFaceSize(env);
        const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
        int face;
        glm::dvec2 pif;
        auto scale = [&](double a, double b, double major) {
            return glm::dvec2((a / major + 1.0) / 2.0 * (sof - 1), (b / major + 1.0) / 2.0 * (sof - 1));
        };
        if (ax >= ay && ax >= az) {
            // (0, 0, 0) (not reachable for a normalised d) is +X at (0, 0), as in the library.
            face = d.x > 0 || ax == 0 ? kExrPosX : kExrNegX;
            pif = ax == 0 ? glm::dvec2(0.0) : scale(d.y, d.z, ax);
        } else if (ay >= az) {
            face = d.y > 0 ? kExrPosY : kExrNegY;
            pif = scale(d.x, d.z, ay);
        } else {
            face = d.z > 0 ? kExrPosZ : kExrNegZ;
            pif = scale(d.x, d.y, az);
        }
        const glm::dvec2 p = exrCubePixelPosition(face, sof, pif);
        x = p.x + 0.5;
        y = p.y + 0.5;
        return true;
    }
    double a, b;
    if (env.layout == Layout::Angular) {
        const double theta = std::acos(std::clamp(d.z, -1.0, 1.0));
        const double rho = std::hypot(d.x, d.y);
        const double r = theta / kPi;
        a = rho > 0 ? r * d.x / rho : r;
        b = rho > 0 ? r * d.y / rho : 0.0;
    } else {
        glm::dvec3 h = d + glm::dvec3(0.0, 0.0, 1.0);
        const double len = glm::length(h);
        if (len < 1e-12) {
            a = 1.0, b = 0.0;
        } else {
            h /= len;
            a = h.x, b = h.y;
        }
    }
    x = 0.5 * (a + 1.0) * env.width;
    y = 0.5 * (1.0 - b) * env.height;
    return true;
}

namespace {
// Right-hand rule about +Y: +X -> (c, 0, -s).
glm::dmat3 yawMatrix(double deg) {
    const double a = deg * kPi / 180.0, c = std::cos(a), s = std::sin(a);
    return glm::dmat3(glm::dvec3(c, 0, -s), glm::dvec3(0, 1, 0), glm::dvec3(s, 0, c));
}
}  // namespace

std::string_view latLongSourceName(LatLongSource s) {
    switch (s) {
        case LatLongSource::Option:
            return "option";
        case LatLongSource::Engine:
            return "engine";
        case LatLongSource::File:
            return "file";
        case LatLongSource::Default:
            break;
    }
    return "default";
}

glm::dmat3 frameTransform(const FrameOptions& frame) {
    glm::dmat3 t(1.0);
    // Exact quarter turns stay exact (cos 90 degrees is not 0 in floating point).
    if (frame.reading_yaw_deg == 90.0 || frame.reading_yaw_deg == -90.0) {
        const double s = frame.reading_yaw_deg > 0 ? 1.0 : -1.0;
        t = glm::dmat3(glm::dvec3(0, 0, -s), glm::dvec3(0, 1, 0), glm::dvec3(s, 0, 0));
    } else if (frame.reading_yaw_deg != 0.0) {
        t = yawMatrix(frame.reading_yaw_deg);
    }
    if (frame.up_z) {
        // (x, y, z) -> (x, z, -y); glm is column-major: columns are the images of the axes.
        const glm::dmat3 u(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0));
        t = u * t;
    }
    if (frame.rotate_y_deg != 0.0) t = yawMatrix(frame.rotate_y_deg) * t;
    if (frame.rotate) t = glm::mat3_cast(glm::normalize(*frame.rotate)) * t;
    if (frame.flip_x) t = glm::dmat3(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)) * t;
    return t;
}

Result<EnvLayout> detectLayout(const LayoutHints& hints, int width, int height) {
    EnvLayout env;
    env.width = width;
    env.height = height;
    auto checked = [&](EnvLayout e) -> Result<EnvLayout> {
        PROBE_TRY(validateLayout(e));
        return e;
    };
    if (!hints.probe_layout.empty()) {
        auto l = parseLayout(hints.probe_layout);
        if (!l || *l == Layout::Faces)
            return makeError(ErrorCode::InputInvalid, "unknown probe:layout attribute '" + hints.probe_layout + "'", {},
                             ErrorHint::Layout);
        env.layout = *l;
        if (!hints.probe_convention.empty()) {
            auto c = parseConvention(hints.probe_convention);
            if (!c)
                return makeError(ErrorCode::InputInvalid,
                                 "unknown probe:latlongConvention attribute '" + hints.probe_convention + "'", {},
                                 ErrorHint::LatLongConvention);
            env.convention = *c;
        }
        return checked(env);
    }
    if (hints.exr_envmap == 0) {
        env.layout = Layout::LatLong;
        env.convention = LatLongConvention::OpenExr;
        return checked(env);
    }
    if (hints.exr_envmap == 1) {
        env.layout = Layout::ExrCube;
        return checked(env);
    }
    if (hints.textureformat == "LatLong Environment") {
        // OpenImageIO's lat-long environments have +Z at the centre and +X at u = 1/4, like ImfEnvmap.
        env.layout = Layout::LatLong;
        env.convention = LatLongConvention::OpenExr;
        return checked(env);
    }
    if (hints.dds_cubemap || hints.textureformat == "CubeFace Environment") {
        if (height == 6 * width)
            env.layout = Layout::VStrip;
        else if (2 * width == 3 * height)
            env.layout = Layout::Cube3x2;
        else if (width == 6 * height)
            env.layout = Layout::HStrip;
        else
            return makeError(ErrorCode::InputInvalid,
                             "cube map of unexpected shape " + std::to_string(width) + "x" + std::to_string(height), {},
                             ErrorHint::Layout);
        return checked(env);
    }
    const long long w = width, h = height;
    if (w == 2 * h)
        env.layout = Layout::LatLong;
    else if (3 * w == 4 * h)
        env.layout = Layout::HCross;
    else if (4 * w == 3 * h)
        env.layout = Layout::VCross;
    else if (w == 6 * h)
        env.layout = Layout::HStrip;
    else if (h == 6 * w)
        env.layout = Layout::VStrip;
    else if (w == h)
        return makeError(ErrorCode::InputInvalid, "square image is ambiguous (angular or mirror ball)", {},
                         ErrorHint::LayoutSquare);
    else
        return makeError(ErrorCode::InputInvalid,
                         "aspect ratio " + std::to_string(width) + "x" + std::to_string(height) +
                             " matches no environment layout (2:1, 4:3, 3:4, 6:1, 1:6)",
                         {}, ErrorHint::Layout);
    return checked(env);
}

}  // namespace probe
