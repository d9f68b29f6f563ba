// SPDX-License-Identifier: Apache-2.0
#include "shadow_set.h"

#include <cmath>
#include <filesystem>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <nlohmann/json.hpp>

namespace probe::view {

using nlohmann::json;

static bool readMat(const json& j, glm::dmat4& m) {
    if (!j.is_array() || j.size() != 16) return false;
    for (int i = 0; i < 16; ++i) {
        if (!j[size_t(i)].is_number()) return false;
        m[i / 4][i % 4] = j[size_t(i)].get<double>();  // column-major
    }
    return true;
}

static bool readVec3(const json& j, glm::dvec3& v) {
    if (!j.is_array() || j.size() != 3) return false;
    for (int i = 0; i < 3; ++i) {
        if (!j[size_t(i)].is_number()) return false;
        v[i] = j[size_t(i)].get<double>();
    }
    return true;
}

Result<std::vector<ShadeLight>> parseShadowJson(const std::string& text, const std::string& path) {
    json j;
    try {
        j = json::parse(text);
    } catch (const std::exception& e) {
        return makeError(ErrorCode::InputInvalid, std::string("not valid JSON (") + e.what() + ")", path);
    }
    auto bad = [&](const std::string& what) {
        return makeError(ErrorCode::InputInvalid, what + " (expected shadowbake's JSON sidecar, docs/shadowbake.md)",
                         path);
    };
    if (!j.is_object() || !j.contains("lights") || !j["lights"].is_array()) return bad("no \"lights\" array");
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    std::vector<ShadeLight> out;
    for (size_t li = 0; li < j["lights"].size(); ++li) {
        const json& jl = j["lights"][li];
        const std::string where = "lights[" + std::to_string(li) + "]";
        if (!jl.is_object()) return bad(where + " is not an object");
        ShadeLight l;
        try {
            l.name = jl.value("name", std::string());
            l.type = jl.value("type", std::string());
            if (l.type != "directional" && l.type != "point" && l.type != "spot")
                return bad(where + ".type is not directional, point or spot");
            if (!readVec3(jl.value("color", json::array({1, 1, 1})), l.color))
                return bad(where + ".color is not 3 numbers");
            l.intensity = jl.value("intensity", 1.0);
            l.range = jl.value("range", 0.0);
            if (jl.contains("direction") && !readVec3(jl["direction"], l.direction))
                return bad(where + ".direction is not 3 numbers");
            if (jl.contains("position") && !readVec3(jl["position"], l.position))
                return bad(where + ".position is not 3 numbers");
            l.inner_cone = jl.value("innerConeAngle", 0.0);
            l.outer_cone = jl.value("outerConeAngle", 0.7853981633974483);
            if (!jl.contains("maps") || !jl["maps"].is_array()) return bad(where + ".maps is not an array");
            for (size_t mi = 0; mi < jl["maps"].size(); ++mi) {
                const json& jm = jl["maps"][mi];
                const std::string mw = where + ".maps[" + std::to_string(mi) + "]";
                ShadowMapInfo m;
                m.file_name = jm.at("file").get<std::string>();
                m.file = (dir / m.file_name).string();
                m.width = jm.at("width").get<int>();
                m.height = jm.at("height").get<int>();
                m.row_zero_ndc_y = jm.value("rowZeroNdcY", 1);
                if (!readMat(jm.at("view"), m.view) || !readMat(jm.at("projection"), m.projection))
                    return bad(mw + ": view/projection are not 16 numbers");
                m.radial = jm.value("depth", std::string("view-z")) == "radial";
                if (!m.radial && !readMat(jm.at("shadowMatrix"), m.shadow_matrix))
                    return bad(mw + ".shadowMatrix is not 16 numbers");
                m.near_plane = jm.at("near").get<double>();
                m.far_plane = jm.at("far").get<double>();
                m.texel_world_size = jm.value("texelWorldSize", 0.0);
                m.texel_world_size_per_metre = jm.value("texelWorldSizePerMetre", 0.0);
                const json& b = jm.at("bias");
                m.bias_constant = b.at("constant").get<double>();
                m.bias_slope = b.at("slope").get<double>();
                m.bias_normal = b.at("normal").get<double>();
                m.face = jm.value("face", -1);
                m.cascade = jm.value("cascade", -1);
                m.split_near = jm.value("splitNear", 0.0);
                m.split_far = jm.value("splitFar", 0.0);
                if (m.width <= 0 || m.height <= 0 || m.width > 16384 || m.height > 16384)
                    return bad(mw + ": width/height out of range");
                l.maps.push_back(std::move(m));
            }
        } catch (const json::exception& e) {
            return bad(where + ": " + e.what());
        }
        out.push_back(std::move(l));
    }
    return out;
}

Result<std::vector<float>> readExrChannel(const std::string& path, const std::string& channel, int& width,
                                          int& height) {
    try {
        Imf::InputFile file(path.c_str());
        const Imath::Box2i dw = file.header().dataWindow();
        width = dw.max.x - dw.min.x + 1;
        height = dw.max.y - dw.min.y + 1;
        if (!file.header().channels().findChannel(channel.c_str()))
            return makeError(ErrorCode::InputInvalid, "no channel '" + channel + "'", path);
        std::vector<float> data(size_t(width) * height);
        Imf::FrameBuffer fb;
        char* base = reinterpret_cast<char*>(data.data()) -
                     (ptrdiff_t(dw.min.x) + ptrdiff_t(dw.min.y) * width) * ptrdiff_t(sizeof(float));
        fb.insert(channel.c_str(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * size_t(width)));
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        return data;
    } catch (const std::exception& e) {
        return makeError(ErrorCode::InputUnreadable, std::string("cannot read the EXR (") + e.what() + ")", path);
    }
}

Status loadShadowMaps(std::vector<ShadeLight>& lights) {
    for (auto& l : lights)
        for (auto& m : l.maps) {
            int w = 0, h = 0;
            auto z = readExrChannel(m.file, "Z", w, h);
            if (!z) return z.error();
            if (w != m.width || h != m.height)
                return makeError(ErrorCode::InputInvalid, "map size differs from the JSON sidecar", m.file);
            m.z = std::move(*z);
        }
    return {};
}

std::vector<ShadeLight> sceneLights(const Scene& scene) {
    std::vector<ShadeLight> out;
    for (const auto& sl : scene.lights) {
        ShadeLight l;
        l.name = sl.name;
        l.type = sl.type;
        l.color = sl.color;
        l.intensity = sl.intensity;
        l.range = sl.range;
        l.inner_cone = sl.inner_cone;
        l.outer_cone = sl.outer_cone;
        l.position = glm::dvec3(sl.world[3]);
        l.direction = glm::normalize(-glm::dvec3(sl.world[2]));
        out.push_back(std::move(l));
    }
    return out;
}

ShadowMapInfo shadowMapInfoFromPlan(const MapPlan& p) {
    ShadowMapInfo m;
    m.width = p.raster.width;
    m.height = p.raster.height;
    m.row_zero_ndc_y = p.raster.row_zero_ndc_y;
    m.view = p.raster.view;
    m.projection = p.raster.projection;
    m.radial = p.radial;
    if (!p.radial) m.shadow_matrix = shadowMatrix(p);
    m.near_plane = p.near_plane;
    m.far_plane = p.far_plane;
    m.texel_world_size = p.texel_world_size;
    m.texel_world_size_per_metre = p.texel_world_size_per_metre;
    m.bias_constant = p.bias_constant;
    m.bias_slope = p.bias_slope;
    m.bias_normal = p.bias_normal;
    m.face = p.face;
    m.cascade = p.cascade;
    m.split_near = p.split_near;
    m.split_far = p.split_far;
    return m;
}

}  // namespace probe::view
