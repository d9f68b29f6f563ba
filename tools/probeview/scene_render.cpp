// SPDX-License-Identifier: Apache-2.0
#include "scene_render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>
#include <numeric>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "gl_util.h"
#include "specular_sheet.h"

namespace probe::view {

// ---------------------------------------------------------------------------------------------
// Camera

Result<ViewCamera> chooseCamera(const Scene& scene, const std::string& name, int width, int height,
                                const glm::dvec3& view_from) {
    const double aspect = double(width) / double(height);
    const SceneCamera* cam = nullptr;
    if (name == "auto") {
        // auto-framed even when the glTF has cameras
    } else if (!name.empty()) {
        for (const auto& c : scene.cameras)
            if (c.name == name) cam = &c;
        if (!cam && std::all_of(name.begin(), name.end(), ::isdigit)) {
            size_t i = std::stoul(name);
            if (i < scene.cameras.size()) cam = &scene.cameras[i];
        }
        if (!cam) {
            std::string known;
            for (size_t i = 0; i < scene.cameras.size(); ++i)
                known += (i ? ", " : "") + std::to_string(i) + " '" + scene.cameras[i].name + "'";
            return makeError(
                ErrorCode::InvalidArgument,
                "no camera '" + name + "' in the scene (cameras: " + (known.empty() ? "none" : known) + ")",
                scene.path);
        }
    } else if (!scene.cameras.empty()) {
        cam = &scene.cameras[0];
    }
    ViewCamera vc;
    if (cam) {
        // The node's world matrix without scale: view = inverse(rigid part).
        glm::dmat4 w = cam->world;
        glm::dvec3 x = glm::normalize(glm::dvec3(w[0])), y = glm::dvec3(w[1]), z;
        y = glm::normalize(y - glm::dot(y, x) * x);
        z = glm::cross(x, y);
        glm::dmat4 rigid(glm::dvec4(x, 0), glm::dvec4(y, 0), glm::dvec4(z, 0), w[3]);
        vc.view = glm::inverse(rigid);
        if (cam->perspective) {
            vc.projection = cam->zfar > 0 ? glm::perspective(cam->yfov, aspect, cam->znear, cam->zfar)
                                          : glm::infinitePerspective(cam->yfov, aspect, cam->znear);
        } else {
            double zf = cam->zfar > 0 ? cam->zfar : 1e4;
            // ymag kept, xmag from the image's aspect ratio (as for yfov), so pixels stay square.
            vc.projection = glm::ortho(-cam->ymag * aspect, cam->ymag * aspect, -cam->ymag, cam->ymag, cam->znear, zf);
        }
        vc.description = "glTF camera '" + cam->name + "'";
        return vc;
    }
    // Auto-frame: the bounding sphere fills the vertical field of view.
    const double fov = glm::radians(40.0);
    glm::dvec3 c = 0.5 * (scene.bounds_min + scene.bounds_max);
    double r = std::max(0.5 * glm::length(scene.bounds_max - scene.bounds_min), 1e-6);
    double fit = std::min(fov, 2.0 * std::atan(std::tan(fov / 2) * aspect));
    double dist = r / std::sin(fit / 2);
    glm::dvec3 dir = glm::normalize(view_from);
    glm::dvec3 up = std::abs(dir.y) > 0.99 ? glm::dvec3(0, 0, -1) : glm::dvec3(0, 1, 0);
    // Pull in from the enclosing-sphere distance until the 8 bounds corners span 90% of the
    // view (bisection on the distance; the sphere distance always fits).
    auto fits = [&](double d) {
        glm::dmat4 v = glm::lookAt(c + dir * d, c, up);
        const double tx = std::tan(fov / 2) * aspect, ty = std::tan(fov / 2);
        for (int k = 0; k < 8; ++k) {
            glm::dvec3 q((k & 1) ? scene.bounds_max.x : scene.bounds_min.x,
                         (k & 2) ? scene.bounds_max.y : scene.bounds_min.y,
                         (k & 4) ? scene.bounds_max.z : scene.bounds_min.z);
            glm::dvec3 pv = glm::dvec3(v * glm::dvec4(q, 1.0));
            if (-pv.z <= 1e-6 * d) return false;
            if (std::abs(pv.x) > 0.9 * tx * -pv.z || std::abs(pv.y) > 0.9 * ty * -pv.z) return false;
        }
        return true;
    };
    double lo = 0.0, hi = 1.5 * dist;  // at the sphere distance the corners may touch the edges
    for (int it = 0; it < 40; ++it) (fits(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
    dist = hi;
    vc.view = glm::lookAt(c + dir * dist, c, up);
    vc.projection = glm::perspective(fov, aspect, std::max(dist - r, 1e-3 * dist) * 0.5, dist + r * 1.5);
    vc.description = "auto-framed";
    return vc;
}

// ---------------------------------------------------------------------------------------------
// Materials: the base colour factors libprobe read with the scene.

std::vector<glm::dvec3> baseColors(const Scene& scene) {
    std::vector<glm::dvec3> out;
    out.reserve(scene.materials.size());
    for (const SceneMaterial& m : scene.materials) out.push_back(glm::dvec3(m.base_color));
    return out;
}

// ---------------------------------------------------------------------------------------------
// Geometry upload: triangles sorted by material; vertex normals from the glTF (Scene::normals)
// where the primitive has NORMAL, else rebuilt from the triangles (smoothNormals) or flat.

struct SceneBatches {
    std::unique_ptr<GlMesh> mesh;
    std::vector<std::pair<uint32_t, std::pair<size_t, size_t>>> ranges;  // material -> (first index, count)
};

// Smooth vertex normals for a triangle soup: corners at the same position (bit-exact) share the
// area-weighted face normals of the triangles around them whose normal is within
// `crease_deg` of their own; sharper edges stay hard. Without a crease limit (crease >= 180)
// this is the usual weighted average.
static std::vector<glm::dvec3> smoothNormals(const Scene& scene, double crease_deg) {
    const size_t nt = scene.triangles.size();
    std::vector<glm::dvec3> face(nt);  // area-weighted (length = 2 * area)
    for (size_t t = 0; t < nt; ++t) {
        const auto& p = scene.triangles[t].p;
        face[t] = glm::cross(p[1] - p[0], p[2] - p[0]);
    }
    struct Key {
        double x, y, z;
        bool operator<(const Key& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
    };
    std::map<Key, std::vector<uint32_t>> corners;  // position -> triangle*3 + corner
    for (size_t t = 0; t < nt; ++t)
        for (int c = 0; c < 3; ++c) {
            const glm::dvec3& p = scene.triangles[t].p[c];
            corners[Key{p.x, p.y, p.z}].push_back(uint32_t(t * 3 + size_t(c)));
        }
    const double cos_crease = std::cos(glm::radians(crease_deg));
    std::vector<glm::dvec3> out(nt * 3);
    for (const auto& [key, list] : corners) {
        for (uint32_t a : list) {
            glm::dvec3 na = face[a / 3];
            double la = glm::length(na);
            glm::dvec3 sum(0.0);
            for (uint32_t b : list) {
                glm::dvec3 nb = face[b / 3];
                double lb = glm::length(nb);
                if (la > 0 && lb > 0 && glm::dot(na, nb) >= cos_crease * la * lb) sum += nb;
            }
            double ls = glm::length(sum);
            out[a] = ls > 0 ? sum / ls : (la > 0 ? na / la : glm::dvec3(0, 1, 0));
        }
    }
    return out;
}

static SceneBatches uploadScene(const Scene& scene, double crease_deg) {
    std::vector<size_t> order(scene.triangles.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return scene.triangles[a].material < scene.triangles[b].material; });
    // The glTF's NORMAL attribute where the primitive has one; rebuilt (or flat) elsewhere.
    const bool any_missing =
        std::any_of(scene.triangles.begin(), scene.triangles.end(), [](const SceneTriangle& t) { return t.n < 0; });
    std::vector<glm::dvec3> smooth;
    if (crease_deg > 0 && any_missing) smooth = smoothNormals(scene, crease_deg);
    std::vector<glm::vec3> pos, nrm;
    std::vector<glm::vec2> uv;
    std::vector<unsigned> idx;
    pos.reserve(order.size() * 3);
    SceneBatches out;
    for (size_t k = 0; k < order.size(); ++k) {
        const SceneTriangle& t = scene.triangles[order[k]];
        glm::dvec3 n = glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
        double len = glm::length(n);
        n = len > 0 ? n / len : glm::dvec3(0, 1, 0);
        for (int c = 0; c < 3; ++c) {
            pos.emplace_back(t.p[c]);
            if (t.n >= 0)
                nrm.emplace_back(scene.normals[size_t(t.n)][size_t(c)]);
            else
                nrm.emplace_back(smooth.empty() ? n : smooth[order[k] * 3 + size_t(c)]);
            uv.emplace_back(t.uv >= 0 ? glm::vec2(scene.uvs[size_t(t.uv)][size_t(c)]) : glm::vec2(0.0f));
            idx.push_back(unsigned(idx.size()));
        }
        if (out.ranges.empty() || out.ranges.back().first != t.material) out.ranges.push_back({t.material, {k * 3, 0}});
        out.ranges.back().second.second += 3;
    }
    out.mesh = std::make_unique<GlMesh>(pos, nrm, uv, idx);
    return out;
}

// ---------------------------------------------------------------------------------------------
// The view

// ProbeLight.type of shaders/lights.glsl: 0 directional, 1 point, 2 spot.
static int lightType(LightKind t) { return t == LightKind::Directional ? 0 : t == LightKind::Point ? 1 : 2; }

// The shadow maps of light `l` as textures (kept alive in `textures`) and their uniforms; the
// shader's shadow kind: 0 none, 1 2D maps (cascades or a spot), 2 a cube.
static int bindShadowMaps(GlProgram& prog, const ShadeLight& l, const ViewCamera& camera,
                          std::vector<std::unique_ptr<GlTexture>>& textures) {
    int kind = 0;
    if (!l.maps.empty()) {
        bool cube = l.maps[0].radial;
        if (cube) {
            // Six faces in order +X -X +Y -Y +Z -Z (the JSON's `face`).
            std::vector<const float*> faces(6, nullptr);
            for (const auto& m : l.maps)
                if (m.face >= 0 && m.face < 6) faces[size_t(m.face)] = m.z.data();
            if (std::find(faces.begin(), faces.end(), nullptr) == faces.end()) {
                textures.push_back(std::make_unique<GlTexture>(l.maps[0].width, faces));
                textures.back()->bind(5);
                kind = 2;
                prog.set("u_texel_size[0]", float(l.maps[0].texel_world_size_per_metre));
                prog.set("u_bias[0].constant", float(l.maps[0].bias_constant));
                prog.set("u_bias[0].slope", float(l.maps[0].bias_slope));
                prog.set("u_bias[0].normal", float(l.maps[0].bias_normal));
            }
        } else {
            int n = std::min<int>(4, int(l.maps.size()));
            glm::vec4 split_far(0.0f);
            for (int i = 0; i < n; ++i) {
                const ShadowMapInfo& m = l.maps[size_t(i)];
                textures.push_back(std::make_unique<GlTexture>(m.width, m.height, 1, m.z.data(), false, false));
                textures.back()->bind(1 + i);
                std::string s = "[" + std::to_string(i) + "]";
                prog.set(("u_shadow_matrix" + s).c_str(), glm::mat4(m.shadow_matrix));
                prog.set(("u_texel_size" + s).c_str(),
                         float(m.texel_world_size > 0 ? m.texel_world_size : m.texel_world_size_per_metre));
                prog.set(("u_bias" + s + ".constant").c_str(), float(m.bias_constant));
                prog.set(("u_bias" + s + ".slope").c_str(), float(m.bias_slope));
                prog.set(("u_bias" + s + ".normal").c_str(), float(m.bias_normal));
                split_far[i] = float(m.split_far);
            }
            kind = 1;
            prog.set("u_cascades", l.maps[0].cascade >= 0 ? n : 1);
            prog.set("u_perspective", l.type == LightKind::Spot ? 1 : 0);
            prog.set("u_split_far", split_far);
            prog.set("u_camera_view", glm::mat4(camera.view));
        }
    }
    return kind;
}

// The four render targets as the ViewImages planes.
static ViewImages readImages(const GlTarget& target, const ViewOptions& opt) {
    ViewImages out;
    std::vector<float> rad = target.read(0, 4), mask = target.read(1, 4), world = target.read(2, 4),
                       normal = target.read(3, 4);
    const size_t n = size_t(opt.width) * opt.height;
    out.radiance = RgbImage(opt.width, opt.height);
    out.coverage.resize(n);
    out.mask.resize(n);
    out.world.resize(n * 3);
    out.normal.resize(n * 3);
    for (size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) {
            out.radiance.rgb[i * 3 + size_t(c)] = rad[i * 4 + size_t(c)];
            out.world[i * 3 + size_t(c)] = world[i * 4 + size_t(c)];
            out.normal[i * 3 + size_t(c)] = normal[i * 4 + size_t(c)];
        }
        out.coverage[i] = world[i * 4 + 3];
        out.mask[i] = mask[i * 4];
    }
    return out;
}

// The split-sum IBL inputs of scene.frag: textures on units 6 (cube) and 7 (table), and the eye
// (v = normalize(eye - p) for perspective cameras, the camera's +Z axis for orthographic ones).
static void setIblUniforms(const GlProgram& prog, const IblTextures* ibl, const ViewCamera& camera) {
    prog.set("u_ibl_radiance", 6);
    prog.set("u_ibl_lut", 7);
    prog.set("u_has_ibl", ibl ? 1 : 0);
    if (!ibl) return;
    ibl->bind(6, 7);
    prog.set("u_ibl_levels", float(ibl->levels()));
    const glm::dmat4 cam_to_world = glm::inverse(camera.view);
    const bool ortho = camera.projection[2][3] == 0.0;
    prog.set("u_eye_ortho", ortho ? 1 : 0);
    prog.set("u_eye", glm::vec3(cam_to_world[3]));
    prog.set("u_eye_dir", glm::vec3(glm::normalize(glm::dvec3(cam_to_world[2]))));
}

Result<ViewImages> renderView(const Scene& scene, const std::vector<glm::dvec3>& base_colors, const ShLighting& sh,
                              const std::vector<ShadeLight>& lights, const ViewCamera& camera, const ViewOptions& opt) {
    auto prog = GlProgram::build("scene.vert", "scene.frag");
    if (!prog) return prog.error();
    GlTarget target(opt.width, opt.height, {GL_RGBA32F, GL_RGBA32F, GL_RGBA32F, GL_RGBA32F});
    if (!target.complete()) return makeError(ErrorCode::InvalidArgument, "scene framebuffer incomplete");
    SceneBatches batches = uploadScene(scene, opt.crease_deg);
    target.clear({glm::vec4(0.0f), glm::vec4(0.0f), glm::vec4(0.0f), glm::vec4(0.0f)});
    glDisable(GL_CULL_FACE);
    glEnable(GL_DEPTH_TEST);
    prog->use();
    prog->set("u_view_proj", glm::mat4(camera.projection * camera.view));
    prog->set("u_sh_r", lightingMatrix(sh, 0));
    prog->set("u_sh_g", lightingMatrix(sh, 1));
    prog->set("u_sh_b", lightingMatrix(sh, 2));
    prog->set("u_has_texture", 0);
    prog->set("u_base_texture", 0);
    prog->set("u_shadow0", 1);
    prog->set("u_shadow1", 2);
    prog->set("u_shadow2", 3);
    prog->set("u_shadow3", 4);
    prog->set("u_shadow_cube", 5);
    prog->set("u_filter", int(opt.filter));
    setIblUniforms(*prog, opt.ibl, camera);
    // Base-colour textures (sRGB8_ALPHA8, mipmapped), one per Scene::color_textures entry.
    std::vector<std::unique_ptr<GlSrgbTexture>> color_textures;
    for (const ColorTexture& ct : scene.color_textures)
        color_textures.push_back(std::make_unique<GlSrgbTexture>(ct.width, ct.height, ct.rgba.data(), ct.wrap_s,
                                                                 ct.wrap_t, ct.mag_filter == TextureFilter::Nearest));
    auto drawAll = [&]() {
        for (const auto& [mat, range] : batches.ranges) {
            glm::vec3 base = mat < base_colors.size() ? glm::vec3(base_colors[mat]) : glm::vec3(1.0f);
            prog->set("u_base_color", glm::vec4(base, 1.0f));
            const bool known = mat < scene.materials.size();
            prog->set("u_metallic", known ? float(scene.materials[mat].metallic) : 1.0f);
            prog->set("u_roughness", known ? float(scene.materials[mat].roughness) : 1.0f);
            int tex = mat < scene.materials.size() ? scene.materials[mat].color_texture : -1;
            if (tex >= 0 && size_t(tex) < color_textures.size()) {
                color_textures[size_t(tex)]->bind(0);
                prog->set("u_has_texture", 1);
            } else {
                prog->set("u_has_texture", 0);
            }
            batches.mesh->drawRange(range.first, range.second);
        }
    };

    // Pass 1: SH irradiance, depth written.
    glDisable(GL_BLEND);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    prog->set("u_pass_light", -1);
    drawAll();

    // One additive pass per light on the same depth.
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
    glBlendEquation(GL_FUNC_ADD);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    for (size_t k = 0; k < lights.size(); ++k) {
        const ShadeLight& l = lights[k];
        prog->set("u_pass_light", int(k));
        prog->set("u_lamp.type", lightType(l.type));
        prog->set("u_lamp.color", glm::vec3(l.color));
        prog->set("u_lamp.intensity", float(l.intensity));
        prog->set("u_lamp.position", glm::vec3(l.position));
        prog->set("u_lamp.direction", glm::vec3(glm::normalize(l.direction)));
        prog->set("u_lamp.range", float(l.range));
        prog->set("u_lamp.inner_cone", float(l.inner_cone));
        prog->set("u_lamp.outer_cone", float(l.outer_cone));
        std::vector<std::unique_ptr<GlTexture>> textures;
        const int kind = bindShadowMaps(*prog, l, camera, textures);
        prog->set("u_shadow_kind", kind);
        drawAll();
    }
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    std::string err = glErrorString();
    if (!err.empty()) return makeError(ErrorCode::InvalidArgument, "scene render: " + err);

    return readImages(target, opt);
}

// ---------------------------------------------------------------------------------------------
// Light depth

Result<std::vector<float>> renderLightDepth(const Scene& scene, const ShadowMapInfo& map) {
    auto prog = GlProgram::build("light_depth.vert", "light_depth.frag");
    if (!prog) return prog.error();
    GlTarget target(map.width, map.height, {GL_R32F});
    if (!target.complete()) return makeError(ErrorCode::InvalidArgument, "R32F framebuffer incomplete");
    std::vector<glm::vec3> pos;
    std::vector<unsigned> idx;
    pos.reserve(scene.triangles.size() * 3);
    for (const auto& t : scene.triangles)
        for (int c = 0; c < 3; ++c) {
            // Positions relative to the light's eye in double first, so float rounding is
            // relative to the light distance (as in the CPU rasteriser's double transform).
            pos.emplace_back(glm::dvec3(map.view * glm::dvec4(t.p[c], 1.0)));
            idx.push_back(unsigned(idx.size()));
        }
    GlMesh mesh(pos, {}, {}, idx);
    const float inf = std::numeric_limits<float>::infinity();
    target.clear({glm::vec4(inf)});
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    prog->use();
    // Cube faces (rowZeroNdcY = -1) keep GL's bottom-up rows; the other maps put NDC y = +1 in row 0.
    prog->set("u_view", glm::mat4(1.0f));  // positions are already in view space (transformed in double)
    prog->set("u_projection", glm::mat4(map.projection));
    prog->set("u_radial", map.radial ? 1 : 0);
    mesh.draw();
    std::string err = glErrorString();
    if (!err.empty()) return makeError(ErrorCode::InvalidArgument, "light depth: " + err);
    return target.read(0, 1, map.row_zero_ndc_y > 0);
}

}  // namespace probe::view
