// SPDX-License-Identifier: Apache-2.0
#include "shadow_set.h"

#include <cmath>
#include <filesystem>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>

#include <probe/shadow_sidecar.h>

namespace probe::view {

Result<std::vector<ShadeLight>> parseShadowJson(const std::string& text, const std::string& path) {
    Result<ShadowSidecar> sidecar = parseShadowSidecar(text);
    if (!sidecar) return makeError(sidecar.error().code, sidecar.error().message, path);
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    std::vector<ShadeLight> out;
    for (const SidecarLight& sl : sidecar->lights) {
        ShadeLight l;
        l.name = sl.name;
        l.type = sl.type;
        l.color = sl.color;
        l.intensity = sl.intensity;
        l.range = sl.range;
        l.direction = sl.direction;
        l.position = sl.position;
        l.inner_cone = sl.inner_cone;
        l.outer_cone = sl.outer_cone;
        for (const SidecarMap& sm : sl.maps) {
            if (sm.width > 16384 || sm.height > 16384)
                return makeError(ErrorCode::InputInvalid, "map " + sm.file + ": width/height above 16384", path);
            ShadowMapInfo m;
            m.file_name = sm.file;
            m.file = (dir / sm.file).string();
            m.width = sm.width;
            m.height = sm.height;
            m.row_zero_ndc_y = sm.row_zero_ndc_y;
            m.view = sm.view;
            m.projection = sm.projection;
            m.radial = sm.radial;
            if (sm.shadow_matrix) m.shadow_matrix = *sm.shadow_matrix;
            m.near_plane = sm.near_plane;
            m.far_plane = sm.far_plane;
            m.texel_world_size = sm.texel_world_size;
            m.texel_world_size_per_metre = sm.texel_world_size_per_metre;
            m.bias_constant = sm.bias_constant;
            m.bias_slope = sm.bias_slope;
            m.bias_normal = sm.bias_normal;
            m.face = sm.face;
            m.cascade = sm.cascade;
            m.split_near = sm.split_near;
            m.split_far = sm.split_far;
            l.maps.push_back(std::move(m));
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
        l.type = lightKindName(sl.type);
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
