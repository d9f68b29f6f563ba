// SPDX-License-Identifier: Apache-2.0
// Reading shadowbake's JSON sidecar (written by bakeShadows() in shadow_bake.cpp; the fields are
// listed in docs/shadowbake.md#outputs).
#include <probe/shadow_sidecar.h>

#include <nlohmann/json.hpp>

namespace probe {

namespace {

using nlohmann::json;

bool readMat(const json& j, glm::dmat4& m) {
    if (!j.is_array() || j.size() != 16) return false;
    for (int i = 0; i < 16; ++i) {
        if (!j[size_t(i)].is_number()) return false;
        m[i / 4][i % 4] = j[size_t(i)].get<double>();  // column-major
    }
    return true;
}

bool readVec3(const json& j, glm::dvec3& v) {
    if (!j.is_array() || j.size() != 3) return false;
    for (int i = 0; i < 3; ++i) {
        if (!j[size_t(i)].is_number()) return false;
        v[i] = j[size_t(i)].get<double>();
    }
    return true;
}

Error bad(const std::string& what) {
    return makeError(ErrorCode::InputInvalid, what + " (expected shadowbake's JSON sidecar, docs/shadowbake.md)");
}

// One entry of "maps"; json::at() throws for missing fields, caught by the caller.
Result<SidecarMap> parseMap(const json& jm, const std::string& where) {
    SidecarMap m;
    if (!jm.is_object()) return bad(where + " is not an object");
    m.file = jm.at("file").get<std::string>();
    m.width = jm.at("width").get<int>();
    m.height = jm.at("height").get<int>();
    if (m.width <= 0 || m.height <= 0 || m.width > 32768 || m.height > 32768)
        return bad(where + ": width/height outside 1..32768");
    m.row_zero_ndc_y = jm.value("rowZeroNdcY", 1);
    m.face = jm.value("face", -1);
    m.cascade = jm.value("cascade", -1);
    m.split_near = jm.value("splitNear", 0.0);
    m.split_far = jm.value("splitFar", 0.0);
    if (!readMat(jm.at("view"), m.view) || !readMat(jm.at("projection"), m.projection))
        return bad(where + ": view/projection are not 16 numbers");
    m.view_projection = m.projection * m.view;
    if (jm.contains("viewProjection") && !readMat(jm["viewProjection"], m.view_projection))
        return bad(where + ".viewProjection is not 16 numbers");
    m.radial = jm.value("depth", std::string("view-z")) == "radial";
    if (!m.radial) {
        glm::dmat4 s;
        if (!readMat(jm.at("shadowMatrix"), s)) return bad(where + ".shadowMatrix is not 16 numbers");
        m.shadow_matrix = s;
    }
    m.near_plane = jm.at("near").get<double>();
    m.far_plane = jm.at("far").get<double>();
    m.texel_world_size = jm.value("texelWorldSize", 0.0);
    m.texel_world_size_per_metre = jm.value("texelWorldSizePerMetre", 0.0);
    const json& b = jm.at("bias");
    m.bias_constant = b.at("constant").get<double>();
    m.bias_slope = b.at("slope").get<double>();
    m.bias_normal = b.at("normal").get<double>();
    m.moments = jm.value("moments", std::string());
    return m;
}

Result<SidecarLight> parseLight(const json& jl, const std::string& where) {
    if (!jl.is_object()) return bad(where + " is not an object");
    SidecarLight l;
    l.name = jl.value("name", std::string());
    l.type = jl.value("type", std::string());
    if (l.type != "directional" && l.type != "point" && l.type != "spot")
        return bad(where + ".type is not directional, point or spot");
    if (jl.contains("node") && jl["node"].is_number_integer()) l.node = jl["node"].get<int>();
    if (!readVec3(jl.value("color", json::array({1, 1, 1})), l.color)) return bad(where + ".color is not 3 numbers");
    l.intensity = jl.value("intensity", 1.0);
    l.range = jl.value("range", 0.0);
    if (jl.contains("direction") && !readVec3(jl["direction"], l.direction))
        return bad(where + ".direction is not 3 numbers");
    if (jl.contains("position") && !readVec3(jl["position"], l.position))
        return bad(where + ".position is not 3 numbers");
    l.inner_cone = jl.value("innerConeAngle", 0.0);
    l.outer_cone = jl.value("outerConeAngle", 0.7853981633974483);
    if (jl.contains("planar") && jl["planar"].is_object()) {
        glm::dmat4 p;
        if (!readMat(jl["planar"].at("matrix"), p)) return bad(where + ".planar.matrix is not 16 numbers");
        l.planar = p;
    }
    if (!jl.contains("maps") || !jl["maps"].is_array()) return bad(where + ".maps is not an array");
    for (size_t mi = 0; mi < jl["maps"].size(); ++mi) {
        Result<SidecarMap> m = parseMap(jl["maps"][mi], where + ".maps[" + std::to_string(mi) + "]");
        if (!m) return m.error();
        l.maps.push_back(std::move(*m));
    }
    return l;
}

}  // namespace

Result<ShadowSidecar> parseShadowSidecar(std::string_view text) {
    json j = json::parse(text, nullptr, false);
    if (j.is_discarded()) return bad("not valid JSON");
    if (!j.is_object() || !j.contains("lights") || !j["lights"].is_array()) return bad("no \"lights\" array");
    ShadowSidecar out;
    try {
        out.generator = j.value("generator", std::string());
        out.scene = j.value("scene", std::string());
        for (size_t li = 0; li < j["lights"].size(); ++li) {
            const std::string where = "lights[" + std::to_string(li) + "]";
            try {
                Result<SidecarLight> l = parseLight(j["lights"][li], where);
                if (!l) return l.error();
                out.lights.push_back(std::move(*l));
            } catch (const json::exception& e) {
                return bad(where + ": " + e.what());
            }
        }
    } catch (const json::exception& e) {
        return bad(e.what());
    }
    return out;
}

}  // namespace probe
