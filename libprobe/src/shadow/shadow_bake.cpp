// SPDX-License-Identifier: Apache-2.0
// Light selection, light-view fitting, cascades, shadow matrices, biases, moments, planar
// shadows and the JSON sidecar (docs/shadowbake.md). References: Zhang et al. 2006, "Parallel-split shadow
// maps" (the practical split scheme z_i = λ n (f/n)^(i/N) + (1 − λ)(n + (f − n) i/N));
// Valient 2008, "Stable rendering of cascaded shadow maps" (bounding spheres + texel snapping);
// Donnelly & Lauritzen 2006 (VSM); Annen et al. 2008 (ESM); Blinn 1988, "Me and my (fake)
// shadow" (planar projection matrix).
#include <probe/shadow_bake.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace probe {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kWideSpot = kPi / 3.0;  // outerConeAngle above 60° → cube
const glm::dvec3 kFaceDir[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
const glm::dvec3 kFaceUp[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};

glm::dvec3 lightPosition(const SceneLight& l) { return glm::dvec3(l.world[3]); }

// Light basis (x, y, z) with z = −forward, right-handed.
void lightBasis(const SceneLight& l, glm::dvec3& x, glm::dvec3& y, glm::dvec3& z) {
    glm::dvec3 f = -glm::dvec3(l.world[2]);
    glm::dvec3 ax = glm::dvec3(l.world[0]);
    if (l.node < 0 || glm::length(f) == 0.0) {
        f = glm::length(f) > 0 ? glm::normalize(f) : glm::dvec3(0, 0, -1);
        glm::dvec3 up = std::abs(f.y) > 0.99 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
        x = glm::normalize(glm::cross(f, up));
        y = glm::cross(x, f);
        z = -f;
        return;
    }
    f = glm::normalize(f);
    x = ax - glm::dot(ax, f) * f;
    if (glm::length(x) < 1e-12) {
        glm::dvec3 up = std::abs(f.y) > 0.99 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
        x = glm::cross(f, up);
    }
    x = glm::normalize(x);
    z = -f;
    y = glm::cross(z, x);
}

glm::dmat4 basisView(const glm::dvec3& x, const glm::dvec3& y, const glm::dvec3& z, const glm::dvec3& eye) {
    glm::dmat4 v(1.0);
    for (int c = 0; c < 3; ++c) {
        v[c][0] = x[c];
        v[c][1] = y[c];
        v[c][2] = z[c];
    }
    v[3][0] = -glm::dot(x, eye);
    v[3][1] = -glm::dot(y, eye);
    v[3][2] = -glm::dot(z, eye);
    return v;
}

// Closest distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
double pointTriangleDistance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
    double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return glm::length(ap);
    glm::dvec3 bp = p - b;
    double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return glm::length(bp);
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return glm::length(p - (a + ab * (d1 / (d1 - d3))));
    glm::dvec3 cp = p - c;
    double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return glm::length(cp);
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return glm::length(p - (a + ac * (d2 / (d2 - d6))));
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return glm::length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
    double denom = 1.0 / (va + vb + vc);
    return glm::length(p - (a + ab * (vb * denom) + ac * (vc * denom)));
}

struct Range {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    void add(double v) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
};

void setBias(MapPlan& m, const BiasRecommendation& b) {
    m.bias_constant = b.constant_per_far * std::max(std::abs(m.far_plane), std::abs(m.near_plane));
    m.bias_slope = b.slope;
    m.bias_normal = b.normal;
}

std::string mapFile(const BakeOptions& o, const SceneLight& l, std::size_t k, const std::string& suffix) {
    std::string name = o.prefix + "_" + sanitizedLightName(l, k);
    if (l.node >= 0) name += "_n" + std::to_string(l.node);
    return name + suffix + ".exr";
}

std::string baseName(const std::string& p) {
    auto s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

// How far the scene reaches from a positional light: the farthest vertex and the nearest point
// of any triangle (the far and near planes of its cube faces or spot frustum).
struct RadialExtent {
    double far_d = 0.0;
    double min_d = std::numeric_limits<double>::infinity();
};

Result<RadialExtent> radialExtent(const Scene& scene, const SceneLight& l, const glm::dvec3& pos) {
    RadialExtent e;
    for (const SceneTriangle& t : scene.triangles) {
        for (const auto& p : t.p) e.far_d = std::max(e.far_d, glm::length(p - pos));
        e.min_d = std::min(e.min_d, pointTriangleDistance(pos, t.p[0], t.p[1], t.p[2]));
    }
    if (!(e.far_d > 0.0))
        return makeError(ErrorCode::InputInvalid, "every vertex lies at the light '" + l.name + "' position");
    return e;
}

// Cube faces for a point light or a wide spot.
Status planCube(const Scene& scene, const SceneLight& l, std::size_t li, const BakeOptions& o,
                std::vector<MapPlan>& out) {
    glm::dvec3 pos = lightPosition(l);
    Result<RadialExtent> extent = radialExtent(scene, l, pos);
    if (!extent) return extent.error();
    const double far_d = extent->far_d, min_d = extent->min_d;
    double far_p = far_d * 1.001;
    // any point at radial distance r inside a 90° face has view depth ≥ r/√3
    double near_p = std::max(0.999 * min_d / std::sqrt(3.0), 1e-4 * far_p);
    for (int f = 0; f < 6; ++f) {
        MapPlan m;
        m.light = li;
        m.face = f;
        m.radial = true;
        m.raster.view = glm::lookAt(pos, pos + kFaceDir[f], kFaceUp[f]);
        m.raster.projection = glm::perspective(kPi / 2.0, 1.0, near_p, far_p);
        m.raster.width = m.raster.height = o.size;
        m.raster.row_zero_ndc_y = -1;
        m.raster.depth = DepthKind::Radial;
        m.raster.cull = o.cull;
        m.near_plane = near_p;
        m.far_plane = far_p;
        m.texel_world_size_per_metre = 2.0 * std::tan(kPi / 4.0) / o.size;
        setBias(m, BiasRecommendation{});
        m.file = mapFile(o, l, li, "_f" + std::to_string(f));
        out.push_back(m);
    }
    return {};
}

Status planSpot(const Scene& scene, const SceneLight& l, std::size_t li, const BakeOptions& o,
                std::vector<MapPlan>& out) {
    glm::dvec3 x, y, z;
    lightBasis(l, x, y, z);
    glm::dvec3 pos = lightPosition(l);
    Result<RadialExtent> extent = radialExtent(scene, l, pos);
    if (!extent) return extent.error();
    const double far_d = extent->far_d, min_d = extent->min_d;
    const double fov = 2.0 * l.outer_cone;
    double far_p = far_d * 1.001;
    // inside the frustum view depth ≥ r·cos(half-diagonal angle)
    double cos_diag = 1.0 / std::sqrt(1.0 + 2.0 * std::tan(fov / 2) * std::tan(fov / 2));
    double near_p = std::max(0.999 * min_d * cos_diag, 1e-4 * far_p);
    MapPlan m;
    m.light = li;
    m.raster.view = basisView(x, y, z, pos);
    m.raster.projection = glm::perspective(fov, 1.0, near_p, far_p);
    m.raster.width = m.raster.height = o.size;
    m.raster.row_zero_ndc_y = 1;
    m.raster.depth = DepthKind::ViewZ;
    m.raster.cull = o.cull;
    m.near_plane = near_p;
    m.far_plane = far_p;
    m.texel_world_size_per_metre = 2.0 * std::tan(fov / 2) / o.size;
    setBias(m, BiasRecommendation{});
    m.file = mapFile(o, l, li, "");
    out.push_back(m);
    return {};
}

// Light-space extents of the whole scene.
void sceneLightRanges(const Scene& scene, const glm::dvec3& x, const glm::dvec3& y, const glm::dvec3& z, Range& rx,
                      Range& ry, Range& rz) {
    for (const SceneTriangle& t : scene.triangles)
        for (const auto& p : t.p) {
            rx.add(glm::dot(x, p));
            ry.add(glm::dot(y, p));
            rz.add(glm::dot(z, p));
        }
}

// The orthographic map: centre (cx, cy) and half sizes in light space; z from the scene.
MapPlan orthoPlan(const glm::dvec3& x, const glm::dvec3& y, const glm::dvec3& z, double cx, double cy, double hw,
                  double hh, const Range& rz, const BakeOptions& o) {
    double dz = rz.hi - rz.lo;
    double pad = std::max(1e-3 * std::max({dz, hw, hh}), 1e-9);
    glm::dvec3 eye = cx * x + cy * y + (rz.hi + pad) * z;
    MapPlan m;
    m.raster.view = basisView(x, y, z, eye);
    m.near_plane = 0.5 * pad;
    m.far_plane = pad + dz + 0.5 * pad;
    m.raster.projection = glm::ortho(-hw, hw, -hh, hh, m.near_plane, m.far_plane);
    m.raster.width = m.raster.height = o.size;
    m.raster.row_zero_ndc_y = 1;
    m.raster.depth = DepthKind::ViewZ;
    m.raster.cull = o.cull;
    m.texel_world_size = std::max(2 * hw, 2 * hh) / o.size;
    setBias(m, BiasRecommendation{});
    return m;
}

Result<const SceneCamera*> findCamera(const Scene& scene, const std::string& sel) {
    for (const SceneCamera& c : scene.cameras)
        if (c.name == sel) return &c;
    bool numeric = !sel.empty() && std::all_of(sel.begin(), sel.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    if (numeric) {
        int idx = std::stoi(sel);
        for (const SceneCamera& c : scene.cameras)
            if (c.camera_index == idx) return &c;
    }
    std::string names;
    for (const SceneCamera& c : scene.cameras)
        names += (names.empty() ? "" : ", ") + (c.name.empty() ? std::to_string(c.camera_index) : c.name);
    return makeError(ErrorCode::InputInvalid,
                     "the scene has no camera '" + sel + "' (cameras: " + (names.empty() ? "none" : names) + ")",
                     scene.path);
}

Status planDirectional(const Scene& scene, const SceneLight& l, std::size_t li, const BakeOptions& o,
                       std::vector<MapPlan>& out) {
    glm::dvec3 x, y, z;
    lightBasis(l, x, y, z);
    Range rx, ry, rz;
    sceneLightRanges(scene, x, y, z, rx, ry, rz);
    if (o.camera.empty()) {
        double ext = std::max({rx.hi - rx.lo, ry.hi - ry.lo, rz.hi - rz.lo});
        double minh = std::max(1e-6 * ext, 1e-9);
        double hw = std::max(0.5 * (rx.hi - rx.lo), minh), hh = std::max(0.5 * (ry.hi - ry.lo), minh);
        MapPlan m = orthoPlan(x, y, z, 0.5 * (rx.lo + rx.hi), 0.5 * (ry.lo + ry.hi), hw, hh, rz, o);
        m.light = li;
        m.file = mapFile(o, l, li, "");
        out.push_back(m);
        return {};
    }
    auto cam = findCamera(scene, o.camera);
    if (!cam) return cam.error();
    const SceneCamera& c = **cam;
    glm::dvec3 cpos = glm::dvec3(c.world[3]);
    glm::dvec3 cfwd = glm::normalize(-glm::dvec3(c.world[2]));
    // far: the camera's zfar, clamped to the distance of the farthest scene-bounds corner
    // (splits beyond the scene would be empty); a camera without zfar uses that distance
    // (docs/shadowbake.md). A distance, not a view depth, so that the splits do not change when the
    // camera turns.
    double zn = c.znear, corner_far = 0.0;
    for (int k = 0; k < 8; ++k) {
        glm::dvec3 corner((k & 1) ? scene.bounds_max.x : scene.bounds_min.x,
                          (k & 2) ? scene.bounds_max.y : scene.bounds_min.y,
                          (k & 4) ? scene.bounds_max.z : scene.bounds_min.z);
        corner_far =
            std::max(corner_far, glm::length(corner - cpos));  // distance: independent of the camera's rotation
    }
    double zf = c.zfar > zn ? std::min(c.zfar, corner_far) : corner_far;
    if (!(zf > zn))
        return makeError(ErrorCode::InputInvalid, "the scene lies outside the depth range of camera '" + o.camera + "'",
                         scene.path);
    const int n = std::max(1, o.cascades);
    const double aspect = c.aspect > 0 ? c.aspect : o.aspect;
    for (int i = 0; i < n; ++i) {
        auto split = [&](int k) {
            double s = double(k) / n;
            double uni = zn + (zf - zn) * s;
            if (!(zn > 0.0)) return uni;
            return o.split_lambda * zn * std::pow(zf / zn, s) + (1.0 - o.split_lambda) * uni;
        };
        double a = split(i), b = split(i + 1);
        double centre_d, radius;
        if (c.perspective) {
            double k = std::tan(c.yfov / 2) * std::sqrt(1.0 + aspect * aspect);  // half-diagonal per metre
            centre_d = 0.5 * (a + b) * (1.0 + k * k);
            if (centre_d >= b) {
                centre_d = b;
                radius = b * k;
            } else {
                radius = std::sqrt((centre_d - a) * (centre_d - a) + a * k * a * k);
            }
        } else {
            centre_d = 0.5 * (a + b);
            radius = std::sqrt(c.xmag * c.xmag + c.ymag * c.ymag + 0.25 * (b - a) * (b - a));
        }
        glm::dvec3 centre = cpos + centre_d * cfwd;
        // texel = 2R/(N−1), half size = texel·N/2: the snapped square still contains the sphere
        double texel = 2.0 * radius / (o.size - 1);
        double half = texel * o.size / 2.0;
        double sx = std::round(glm::dot(x, centre) / texel) * texel;
        double sy = std::round(glm::dot(y, centre) / texel) * texel;
        MapPlan m = orthoPlan(x, y, z, sx, sy, half, half, rz, o);
        m.light = li;
        m.cascade = i;
        m.split_near = a;
        m.split_far = b;
        m.file = mapFile(o, l, li, "_c" + std::to_string(i));
        out.push_back(m);
    }
    return {};
}

std::vector<float> gaussianBlur(const std::vector<float>& src, int w, int h, double sigma, const ExecOptions& exec) {
    if (!(sigma > 0.0)) return src;
    int r = int(std::ceil(3.0 * sigma));
    std::vector<double> k(std::size_t(2 * r + 1));
    double sum = 0;
    for (int i = -r; i <= r; ++i) sum += k[std::size_t(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
    for (double& v : k) v /= sum;
    std::vector<float> tmp(src.size()), dst(src.size());
    parallelFor(exec, h, [&](long long j) {
        for (int i = 0; i < w; ++i) {
            double acc = 0;
            for (int t = -r; t <= r; ++t)
                acc += k[std::size_t(t + r)] * src[std::size_t(j) * w + std::clamp(i + t, 0, w - 1)];
            tmp[std::size_t(j) * w + i] = float(acc);
        }
    });
    parallelFor(exec, h, [&](long long j) {
        for (int i = 0; i < w; ++i) {
            double acc = 0;
            for (int t = -r; t <= r; ++t)
                acc += k[std::size_t(t + r)] * tmp[std::size_t(std::clamp(int(j) + t, 0, h - 1)) * w + i];
            dst[std::size_t(j) * w + i] = float(acc);
        }
    });
    return dst;
}

ShadowSidecarLight sidecarLight(const SceneLight& l, const BakeOptions& o) {
    ShadowSidecarLight j;
    j.name = l.name;
    j.type = l.type;
    if (l.node >= 0) j.node = l.node;
    j.light_index = l.light_index;
    j.color = l.color;
    j.intensity = l.intensity;
    j.range = l.range;
    glm::dvec3 x, y, z;
    lightBasis(l, x, y, z);
    j.direction = -z;
    if (l.type != LightKind::Directional) j.position = lightPosition(l);
    j.inner_cone = l.inner_cone;
    j.outer_cone = l.outer_cone;
    if (o.planar) {
        j.planar_plane = *o.planar;
        j.planar = planarShadowMatrix(*o.planar, l);
    }
    return j;
}

}  // namespace

ShadowSidecarMap shadowSidecarMap(const MapPlan& m, const BakeOptions& o) {
    ShadowSidecarMap j;
    j.file = baseName(m.file);
    j.width = m.raster.width;
    j.height = m.raster.height;
    j.row_zero_ndc_y = m.raster.row_zero_ndc_y;
    j.face = m.face;
    j.cascade = m.cascade;
    j.split_near = m.split_near;
    j.split_far = m.split_far;
    j.view = m.raster.view;
    j.projection = m.raster.projection;
    j.view_projection = m.raster.projection * m.raster.view;
    if (!m.radial) j.shadow_matrix = shadowMatrix(m);
    j.near_plane = m.near_plane;
    j.far_plane = m.far_plane;
    j.radial = m.radial;
    j.texel_world_size = m.texel_world_size;
    j.texel_world_size_per_metre = m.texel_world_size_per_metre;
    j.bias_constant = m.bias_constant;
    j.bias_slope = m.bias_slope;
    j.bias_normal = m.bias_normal;
    if (o.moments == MomentsMode::Vsm) {
        j.moments = "vsm";
        j.moments_blur = o.moments_blur;
    } else if (o.moments == MomentsMode::Esm) {
        j.moments = "esm";
        j.esm_exponent = o.esm_exponent;
    }
    return j;
}

std::string sanitizedLightName(const SceneLight& light, std::size_t k) {
    std::string s;
    for (char c : light.name)
        if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
            c == '-')
            s += c;
    if (s.empty())
        s = light.light_index >= 0 ? "light" + std::to_string(light.light_index) : "light" + std::to_string(k);
    return s;
}

SceneLight commandLineLight(LightKind type, const glm::dvec3& position, const glm::dvec3& direction,
                            double outer_cone) {
    SceneLight l;
    l.type = type;
    l.name = type == LightKind::Directional ? "sun" : lightKindName(type);
    l.world = glm::dmat4(1.0);
    glm::dvec3 d = glm::length(direction) > 0 ? glm::normalize(direction) : glm::dvec3(0, 0, -1);
    l.world[2] = glm::dvec4(-d, 0.0);  // the light looks down its −Z
    l.world[3] = glm::dvec4(position, 1.0);
    l.outer_cone = outer_cone;
    return l;
}

glm::dmat4 lightViewMatrix(const SceneLight& light) {
    glm::dvec3 x, y, z;
    lightBasis(light, x, y, z);
    return basisView(x, y, z, lightPosition(light));
}

Result<std::vector<SceneLight>> selectLights(const Scene& scene, const BakeOptions& o) {
    if (o.cli_light) return std::vector<SceneLight>{*o.cli_light};
    if (scene.lights.empty())
        return makeError(ErrorCode::InputInvalid, "the scene has no KHR_lights_punctual light", scene.path,
                         ErrorHint::Light);
    std::vector<SceneLight> out;
    bool numeric =
        !o.light.empty() && std::all_of(o.light.begin(), o.light.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    for (const SceneLight& l : scene.lights)
        if (o.light == "all" || l.name == o.light || (numeric && l.light_index == std::stoi(o.light))) out.push_back(l);
    if (out.empty()) {
        std::string names;
        for (const SceneLight& l : scene.lights)
            names += (names.empty() ? "" : ", ") + (l.name.empty() ? std::string("(unnamed)") : l.name) + " [" +
                     std::to_string(l.light_index) + "]";
        return makeError(ErrorCode::InputInvalid,
                         "no light is named or numbered '" + o.light + "' (lights: " + names + ")", scene.path,
                         ErrorHint::LightNotFound);
    }
    return out;
}

Result<std::vector<MapPlan>> planShadowMaps(const Scene& scene, const std::vector<SceneLight>& lights,
                                            const BakeOptions& o) {
    if (o.size < 1 || o.size > 32768) return makeError(ErrorCode::InvalidArgument, "the map size must be in 1..32768");
    if (o.cascades > 0 && o.camera.empty())
        return makeError(ErrorCode::InvalidArgument, "cascades need a camera (its name or index)");
    if (o.cascades < 0 || o.cascades > 16)
        return makeError(ErrorCode::InvalidArgument, "the cascade count must be in 1..16");
    if (!o.camera.empty() && o.size < 2)
        return makeError(ErrorCode::InvalidArgument, "cascades need a map size of 2 or more");
    std::vector<MapPlan> out;
    for (std::size_t li = 0; li < lights.size(); ++li) {
        const SceneLight& l = lights[li];
        Status s;
        if (l.type == LightKind::Directional)
            s = planDirectional(scene, l, li, o, out);
        else if (l.type == LightKind::Spot && l.outer_cone <= kWideSpot)
            s = planSpot(scene, l, li, o, out);
        else
            s = planCube(scene, l, li, o, out);
        if (!s) return s.error();
    }
    return out;
}

glm::dmat4 shadowMatrix(const MapPlan& m) {
    glm::dmat4 pv = m.raster.projection * m.raster.view;
    glm::dmat4 v = m.raster.view;
    auto row = [](const glm::dmat4& a, int r) { return glm::dvec4(a[0][r], a[1][r], a[2][r], a[3][r]); };
    glm::dvec4 r0 = row(pv, 0), r1 = row(pv, 1), r3 = row(pv, 3);
    double s = m.raster.row_zero_ndc_y;
    glm::dvec4 su = 0.5 * (r0 + r3);      // u = (x/w + 1)/2
    glm::dvec4 sv = 0.5 * (r3 - s * r1);  // v = (1 − s·y/w)/2
    glm::dvec4 sz = -row(v, 2);           // −z_view
    bool perspective = m.raster.projection[3][3] == 0.0;
    glm::dvec4 sw = perspective ? sz : r3;  // spot: w = −z_view = q.z
    glm::dmat4 S(0.0);
    for (int c = 0; c < 4; ++c) {
        S[c][0] = su[c];
        S[c][1] = sv[c];
        S[c][2] = sz[c];
        S[c][3] = sw[c];
    }
    return S;
}

std::optional<glm::dmat4> planarShadowMatrix(const glm::dvec4& plane, const SceneLight& light) {
    glm::dvec4 L;
    if (light.type == LightKind::Directional) {
        glm::dvec3 x, y, z;
        lightBasis(light, x, y, z);
        L = glm::dvec4(z, 0.0);  // toward the light
    } else {
        L = glm::dvec4(lightPosition(light), 1.0);
    }
    glm::dvec4 P = plane;
    double d = glm::dot(P, L);
    if (d == 0.0) return std::nullopt;
    if (d < 0) {
        P = -P;
        d = -d;
    }
    glm::dmat4 M(0.0);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) M[c][r] = (c == r ? d : 0.0) - L[r] * P[c];
    return M;
}

Result<ExrImage> renderShadowMap(const Scene& scene, const MapPlan& m, const BakeOptions& o, const ExecOptions& exec) {
    auto z = rasterizeDepth(scene, m.raster, exec);
    if (!z) return z.error();
    ExrImage img;
    img.width = m.raster.width;
    img.height = m.raster.height;
    img.compression = o.compression;
    img.threads = exec.threads;
    img.channel_names.push_back("Z");
    if (o.moments != MomentsMode::None) {
        std::vector<float> t(z->size());
        double range = m.far_plane - m.near_plane;
        for (std::size_t k = 0; k < t.size(); ++k) {
            float zk = (*z)[k];
            t[k] = std::isinf(zk) ? 1.0f : float(std::clamp((double(zk) - m.near_plane) / range, 0.0, 1.0));
        }
        if (o.moments == MomentsMode::Vsm) {
            std::vector<float> t2(t.size());
            for (std::size_t k = 0; k < t.size(); ++k) t2[k] = t[k] * t[k];
            img.channel_names.push_back("M1");
            img.channel_names.push_back("M2");
            img.data.push_back(std::move(*z));
            img.data.push_back(gaussianBlur(t, img.width, img.height, o.moments_blur, exec));
            img.data.push_back(gaussianBlur(t2, img.width, img.height, o.moments_blur, exec));
        } else {
            for (float& v : t) v = float(std::exp(o.esm_exponent * double(v)));
            img.channel_names.push_back("E");
            img.data.push_back(std::move(*z));
            img.data.push_back(std::move(t));
        }
    } else {
        img.data.push_back(std::move(*z));
    }
    glm::dmat4 flip(1.0);
    flip[2][2] = -1.0;
    ShadowMapAttributes a;
    a.world_to_camera = glm::mat4(flip * m.raster.view);
    glm::dmat4 ndc = shadowMatrix(m);
    for (int c = 0; c < 4; ++c) ndc[c][2] = 0.0;  // z unused
    a.world_to_ndc = glm::mat4(ndc);
    a.radial = m.radial;
    a.near_plane = float(m.near_plane);
    a.far_plane = float(m.far_plane);
    a.row_zero_ndc_y = float(m.raster.row_zero_ndc_y);
    if (o.moments == MomentsMode::Esm) a.esm_exponent = float(o.esm_exponent);
    a.applyTo(img);
    return img;
}

Result<ShadowSidecar> bakeShadows(const Scene& scene, const BakeOptions& o, const ExecOptions& exec,
                                  const std::function<Status(const MapPlan&, const ExrImage&)>& sink) {
    if (o.esm_exponent > 88.0 || !(o.esm_exponent > 0.0))
        return makeError(ErrorCode::InvalidArgument,
                         "the ESM exponent must be in (0, 88] (exp(88 t) must fit a float)");
    if (o.moments_blur < 0.0 || o.moments_blur > 64.0)
        return makeError(ErrorCode::InvalidArgument, "the moments blur must be in [0, 64] texels");
    if (!losslessOnDepth(o.compression))
        return makeError(
            ErrorCode::InvalidArgument,
            "EXR compression " + std::string(exrCompressionName(o.compression)) + " is lossy on float depth");
    auto lights = selectLights(scene, o);
    if (!lights) return lights.error();
    auto plans = planShadowMaps(scene, *lights, o);
    if (!plans) return plans.error();
    ShadowSidecar sidecar;
    sidecar.scene = o.scene_name;
    for (const SceneLight& l : *lights) sidecar.lights.push_back(sidecarLight(l, o));
    // Progress in thousandths of a map: the maps done, plus the share of its bands the current
    // map has rasterised.
    const long long total = 1000 * (long long)plans->size();
    long long done = 0;
    ExecOptions map_exec = exec;
    if (exec.progress)
        map_exec.progress = [&](long long d, long long t) {
            exec.progress(1000 * done + (t > 0 ? 1000 * d / t : 0), total);
        };
    for (const MapPlan& m : *plans) {
        auto img = renderShadowMap(scene, m, o, map_exec);
        if (!img) return img.error();
        if (sink) PROBE_TRY(sink(m, *img));
        sidecar.lights[m.light].maps.push_back(shadowSidecarMap(m, o));
        ++done;
        if (exec.progress) exec.progress(1000 * done, total);
    }
    return sidecar;
}

}  // namespace probe
