// SPDX-License-Identifier: Apache-2.0
// The shadow-map sidecar and EXR attributes (docs/shadowbake.md#json-sidecar): writer and reader in one place.
#include <probe/shadow_sidecar.h>

#include <cmath>
#include <utility>

#include <glm/gtc/type_ptr.hpp>

namespace probe {
namespace {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

Error bad(std::string message) {
    return makeError(ErrorCode::InputInvalid, std::move(message), {}, ErrorHint::ShadowSidecar);
}

ojson matJson(const glm::dmat4& m) {
    ojson a = ojson::array();
    const double* p = glm::value_ptr(m);
    for (int k = 0; k < 16; ++k) a.push_back(p[k] == 0.0 ? 0.0 : p[k]);  // no -0
    return a;
}

ojson vec3Json(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

ojson mapJson(const ShadowSidecarMap& m) {
    ojson j;
    j["file"] = m.file;
    j["width"] = m.width;
    j["height"] = m.height;
    j["rowZeroNdcY"] = m.row_zero_ndc_y;
    if (m.face >= 0) j["face"] = m.face;
    if (m.cascade >= 0) {
        j["cascade"] = m.cascade;
        j["splitNear"] = m.split_near;
        j["splitFar"] = m.split_far;
    }
    j["view"] = matJson(m.view);
    j["projection"] = matJson(m.projection);
    j["viewProjection"] = matJson(m.view_projection);
    if (m.shadow_matrix) j["shadowMatrix"] = matJson(*m.shadow_matrix);
    j["near"] = m.near_plane;
    j["far"] = m.far_plane;
    j["depth"] = m.radial ? "radial" : "view-z";
    if (m.texel_world_size > 0)
        j["texelWorldSize"] = m.texel_world_size;
    else
        j["texelWorldSizePerMetre"] = m.texel_world_size_per_metre;
    j["bias"] = {{"constant", m.bias_constant}, {"slope", m.bias_slope}, {"normal", m.bias_normal}};
    if (m.moments == "vsm") {
        j["moments"] = "vsm";
        j["momentsBlur"] = m.moments_blur;
    } else if (m.moments == "esm") {
        j["moments"] = "esm";
        j["esmExponent"] = m.esm_exponent;
    }
    return j;
}

ojson lightJson(const ShadowSidecarLight& l) {
    ojson j;
    j["name"] = l.name;
    j["type"] = lightKindName(l.type);
    j["node"] = l.node ? ojson(*l.node) : ojson(nullptr);
    if (l.light_index >= 0) j["lightIndex"] = l.light_index;
    j["color"] = vec3Json(l.color);
    j["intensity"] = l.intensity;
    if (l.range > 0) j["range"] = l.range;
    j["direction"] = vec3Json(l.direction);
    if (l.position) j["position"] = vec3Json(*l.position);
    if (l.type == LightKind::Spot) {
        j["innerConeAngle"] = l.inner_cone;
        j["outerConeAngle"] = l.outer_cone;
    }
    j["maps"] = ojson::array();
    for (const ShadowSidecarMap& m : l.maps) j["maps"].push_back(mapJson(m));
    if (l.planar_plane) {
        const glm::dvec4& p = *l.planar_plane;
        j["planar"] =
            l.planar ? ojson{{"plane", {p.x, p.y, p.z, p.w}}, {"matrix", matJson(*l.planar)}} : ojson(nullptr);
    }
    return j;
}

// ---------------------------------------------------------------------------------------------
// Reading. A Field reads one optional member of an object with a type check; `where` is the
// object's JSON path.

struct Fields {
    const json& j;
    std::string where;

    std::string at(const char* key) const { return where.empty() ? std::string(key) : where + "." + key; }
    bool has(const char* key) const { return j.contains(key) && !j[key].is_null(); }

    Status number(const char* key, double& out, bool required = false) const {
        if (!has(key)) return required ? Status(bad(at(key) + " is missing")) : Status();
        if (!j[key].is_number() || !std::isfinite(j[key].get<double>())) return bad(at(key) + " is not a number");
        out = j[key].get<double>();
        return {};
    }
    Status integer(const char* key, int& out, bool required = false) const {
        if (!has(key)) return required ? Status(bad(at(key) + " is missing")) : Status();
        if (!j[key].is_number_integer() || std::abs(j[key].get<long long>()) > (1 << 30))
            return bad(at(key) + " is not an integer");
        out = j[key].get<int>();
        return {};
    }
    Status string(const char* key, std::string& out, bool required = false) const {
        if (!has(key)) return required ? Status(bad(at(key) + " is missing")) : Status();
        if (!j[key].is_string()) return bad(at(key) + " is not a string");
        out = j[key].get<std::string>();
        return {};
    }
    // n numbers into out[0..n).
    Status numbers(const char* key, int n, double* out, bool required = false) const {
        if (!has(key)) return required ? Status(bad(at(key) + " is missing")) : Status();
        const json& a = j[key];
        if (!a.is_array() || a.size() != size_t(n)) return bad(at(key) + " is not " + std::to_string(n) + " numbers");
        for (int k = 0; k < n; ++k) {
            if (!a[size_t(k)].is_number() || !std::isfinite(a[size_t(k)].get<double>()))
                return bad(at(key) + " is not " + std::to_string(n) + " numbers");
            out[k] = a[size_t(k)].get<double>();
        }
        return {};
    }
    Status vec3(const char* key, glm::dvec3& v, bool required = false) const { return numbers(key, 3, &v.x, required); }
    Status mat4(const char* key, glm::dmat4& m, bool required = false) const {
        return numbers(key, 16, glm::value_ptr(m), required);  // column-major, as written
    }
};

Result<ShadowSidecarMap> readMap(const json& jm, const std::string& where) {
    if (!jm.is_object()) return bad(where + " is not an object");
    const Fields f{jm, where};
    ShadowSidecarMap m;
    std::string depth = "view-z";
    PROBE_TRY(f.string("file", m.file, true));
    PROBE_TRY(f.integer("width", m.width, true));
    PROBE_TRY(f.integer("height", m.height, true));
    if (m.width <= 0 || m.height <= 0 || m.width > 16384 || m.height > 16384)
        return bad(where + ": width/height out of range");
    PROBE_TRY(f.integer("rowZeroNdcY", m.row_zero_ndc_y));
    PROBE_TRY(f.integer("face", m.face));
    PROBE_TRY(f.integer("cascade", m.cascade));
    PROBE_TRY(f.number("splitNear", m.split_near));
    PROBE_TRY(f.number("splitFar", m.split_far));
    PROBE_TRY(f.mat4("view", m.view, true));
    PROBE_TRY(f.mat4("projection", m.projection, true));
    m.view_projection = m.projection * m.view;
    PROBE_TRY(f.mat4("viewProjection", m.view_projection));
    PROBE_TRY(f.string("depth", depth));
    if (depth != "view-z" && depth != "radial") return bad(f.at("depth") + " is not view-z or radial");
    m.radial = depth == "radial";
    if (!m.radial) {
        glm::dmat4 s(1.0);
        PROBE_TRY(f.mat4("shadowMatrix", s, true));
        m.shadow_matrix = s;
    }
    PROBE_TRY(f.number("near", m.near_plane, true));
    PROBE_TRY(f.number("far", m.far_plane, true));
    PROBE_TRY(f.number("texelWorldSize", m.texel_world_size));
    PROBE_TRY(f.number("texelWorldSizePerMetre", m.texel_world_size_per_metre));
    if (!f.has("bias") || !jm["bias"].is_object()) return bad(f.at("bias") + " is not an object");
    const Fields b{jm["bias"], f.at("bias")};
    PROBE_TRY(b.number("constant", m.bias_constant, true));
    PROBE_TRY(b.number("slope", m.bias_slope, true));
    PROBE_TRY(b.number("normal", m.bias_normal, true));
    PROBE_TRY(f.string("moments", m.moments));
    if (!m.moments.empty() && m.moments != "vsm" && m.moments != "esm")
        return bad(f.at("moments") + " is not vsm or esm");
    PROBE_TRY(f.number("momentsBlur", m.moments_blur));
    PROBE_TRY(f.number("esmExponent", m.esm_exponent));
    return m;
}

Status readPlanar(const Fields& f, ShadowSidecarLight& l) {
    if (!f.j.contains("planar")) return {};
    l.planar_plane = glm::dvec4(0.0);
    if (f.j["planar"].is_null()) return {};
    if (!f.j["planar"].is_object()) return bad(f.at("planar") + " is not an object or null");
    const Fields p{f.j["planar"], f.at("planar")};
    glm::dmat4 m(1.0);
    PROBE_TRY(p.numbers("plane", 4, &l.planar_plane->x, true));
    PROBE_TRY(p.mat4("matrix", m, true));
    l.planar = m;
    return {};
}

Result<ShadowSidecarLight> readLight(const json& jl, const std::string& where) {
    if (!jl.is_object()) return bad(where + " is not an object");
    const Fields f{jl, where};
    ShadowSidecarLight l;
    PROBE_TRY(f.string("name", l.name));
    std::string type;
    PROBE_TRY(f.string("type", type));
    const std::optional<LightKind> kind = parseLightKind(type);
    if (!kind) return bad(f.at("type") + " is not directional, point or spot");
    l.type = *kind;
    if (f.has("node")) {
        int node = -1;
        PROBE_TRY(f.integer("node", node));
        l.node = node;
    }
    PROBE_TRY(f.integer("lightIndex", l.light_index));
    PROBE_TRY(f.vec3("color", l.color));
    PROBE_TRY(f.number("intensity", l.intensity));
    PROBE_TRY(f.number("range", l.range));
    PROBE_TRY(f.vec3("direction", l.direction));
    if (f.has("position")) {
        glm::dvec3 p(0.0);
        PROBE_TRY(f.vec3("position", p));
        l.position = p;
    }
    PROBE_TRY(f.number("innerConeAngle", l.inner_cone));
    PROBE_TRY(f.number("outerConeAngle", l.outer_cone));
    PROBE_TRY(readPlanar(f, l));
    if (!jl.contains("maps") || !jl["maps"].is_array()) return bad(f.at("maps") + " is not an array");
    for (size_t mi = 0; mi < jl["maps"].size(); ++mi) {
        Result<ShadowSidecarMap> m = readMap(jl["maps"][mi], f.at("maps") + "[" + std::to_string(mi) + "]");
        if (!m) return m.error();
        l.maps.push_back(std::move(*m));
    }
    return l;
}

}  // namespace

ojson ShadowSidecar::toJson() const {
    ojson root;
    root["generator"] = generator;
    root["scene"] = scene;
    root["lights"] = ojson::array();
    for (const ShadowSidecarLight& l : lights) root["lights"].push_back(lightJson(l));
    return root;
}

std::string ShadowSidecar::toText() const { return toJson().dump(2) + "\n"; }

Result<ShadowSidecar> ShadowSidecar::parse(std::string_view text) {
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded()) return bad("malformed JSON");
    if (!j.is_object() || !j.contains("lights") || !j["lights"].is_array()) return bad("no \"lights\" array");
    ShadowSidecar s;
    const Fields f{j, ""};
    PROBE_TRY(f.string("generator", s.generator));
    PROBE_TRY(f.string("scene", s.scene));
    for (size_t li = 0; li < j["lights"].size(); ++li) {
        Result<ShadowSidecarLight> l = readLight(j["lights"][li], "lights[" + std::to_string(li) + "]");
        if (!l) return l.error();
        s.lights.push_back(std::move(*l));
    }
    return s;
}

void ShadowMapAttributes::applyTo(ExrImage& image) const {
    image.m44f_attributes["worldToCamera"] = world_to_camera;
    image.m44f_attributes["worldToNDC"] = world_to_ndc;
    image.string_attributes["probe:depth"] = radial ? "radial" : "view-z";
    image.float_attributes["probe:near"] = near_plane;
    image.float_attributes["probe:far"] = far_plane;
    image.float_attributes["probe:rowZeroNdcY"] = row_zero_ndc_y;
    if (esm_exponent) image.float_attributes["esmExponent"] = *esm_exponent;
}

Result<ShadowMapAttributes> ShadowMapAttributes::from(const ExrImage& image) {
    auto missing = [](const std::string& name) {
        return makeError(ErrorCode::InputInvalid, "no " + name + " attribute (not a shadow map?)", {},
                         ErrorHint::ShadowSidecar);
    };
    ShadowMapAttributes a;
    for (auto [name, dst] :
         {std::pair{"worldToCamera", &a.world_to_camera}, std::pair{"worldToNDC", &a.world_to_ndc}}) {
        const auto it = image.m44f_attributes.find(name);
        if (it == image.m44f_attributes.end()) return missing(name);
        *dst = it->second;
    }
    const auto depth = image.string_attributes.find("probe:depth");
    if (depth == image.string_attributes.end()) return missing("probe:depth");
    if (depth->second != "radial" && depth->second != "view-z")
        return makeError(ErrorCode::InputInvalid, "probe:depth '" + depth->second + "' is not view-z or radial", {},
                         ErrorHint::ShadowSidecar);
    a.radial = depth->second == "radial";
    for (auto [name, dst] : {std::pair{"probe:near", &a.near_plane}, std::pair{"probe:far", &a.far_plane},
                             std::pair{"probe:rowZeroNdcY", &a.row_zero_ndc_y}}) {
        const auto it = image.float_attributes.find(name);
        if (it == image.float_attributes.end()) return missing(name);
        *dst = it->second;
    }
    if (const auto it = image.float_attributes.find("esmExponent"); it != image.float_attributes.end())
        a.esm_exponent = it->second;
    return a;
}

}  // namespace probe
