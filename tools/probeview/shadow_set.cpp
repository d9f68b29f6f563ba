// SPDX-License-Identifier: Apache-2.0
#include "shadow_set.h"

#include <cmath>
#include <filesystem>

#include <probe/image_io.h>
#include <probe/shadow_sidecar.h>

namespace probe::view {

namespace {

ShadowMapInfo mapInfo(const ShadowSidecarMap& j, const std::filesystem::path& dir) {
    ShadowMapInfo m;
    m.file_name = j.file;
    m.file = (dir / j.file).string();
    m.width = j.width;
    m.height = j.height;
    m.row_zero_ndc_y = j.row_zero_ndc_y;
    m.view = j.view;
    m.projection = j.projection;
    m.radial = j.radial;
    if (j.shadow_matrix) m.shadow_matrix = *j.shadow_matrix;
    m.near_plane = j.near_plane;
    m.far_plane = j.far_plane;
    m.texel_world_size = j.texel_world_size;
    m.texel_world_size_per_metre = j.texel_world_size_per_metre;
    m.bias_constant = j.bias_constant;
    m.bias_slope = j.bias_slope;
    m.bias_normal = j.bias_normal;
    m.face = j.face;
    m.cascade = j.cascade;
    m.split_near = j.split_near;
    m.split_far = j.split_far;
    return m;
}

}  // namespace

Result<std::vector<ShadeLight>> parseShadowJson(const std::string& text, const std::string& path) {
    Result<ShadowSidecar> sidecar = ShadowSidecar::parse(text);
    if (!sidecar) return makeError(sidecar.error().code, sidecar.error().message, path, sidecar.error().hint);
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    std::vector<ShadeLight> out;
    for (const ShadowSidecarLight& jl : sidecar->lights) {
        ShadeLight l;
        l.name = jl.name;
        l.type = jl.type;
        l.color = jl.color;
        l.intensity = jl.intensity;
        l.range = jl.range;
        l.direction = jl.direction;
        if (jl.position) l.position = *jl.position;
        l.inner_cone = jl.inner_cone;
        l.outer_cone = jl.outer_cone;
        for (const ShadowSidecarMap& jm : jl.maps) l.maps.push_back(mapInfo(jm, dir));
        out.push_back(std::move(l));
    }
    return out;
}

Result<std::vector<float>> readExrChannel(const std::string& path, const std::string& channel, int& width,
                                          int& height) {
    ReadOptions ro;
    ro.channels = channel;  // one channel, delivered as grey RGB
    Result<Image> img = readImage(path, ro);
    if (!img) return img.error();
    width = img->width;
    height = img->height;
    std::vector<float> data(size_t(width) * height);
    for (size_t k = 0; k < data.size(); ++k) data[k] = img->rgb[3 * k];
    return data;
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
    ShadowMapInfo m = mapInfo(shadowSidecarMap(p, BakeOptions{}), {});
    m.file.clear();
    m.file_name.clear();
    return m;
}

}  // namespace probe::view
