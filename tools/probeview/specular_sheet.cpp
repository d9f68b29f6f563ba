// SPDX-License-Identifier: Apache-2.0
#include "specular_sheet.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "draw2d.h"
#include "sphere_render.h"

namespace probe::view {

Status checkLevelRoughness(const KtxCube& cube, const std::string& path) {
    for (const auto& [key, value] : cube.key_values) {
        if (key != "probe:roughness") continue;
        std::istringstream in(value);
        const size_t n = cube.levels.size();
        double r = 0.0;
        size_t k = 0;
        for (; in >> r; ++k) {
            const double want = n > 1 ? double(k) / double(n - 1) : 0.0;
            if (k >= n || std::abs(r - want) > 1e-6)
                return makeError(ErrorCode::InputInvalid,
                                 "KTX2: level " + std::to_string(k) + " has roughness " + std::to_string(r) +
                                     "; the split-sum shading needs level k of N at k/(N-1) (specular's default chain)",
                                 path);
        }
        if (k != n)
            return makeError(
                ErrorCode::InputInvalid,
                "KTX2: probe:roughness lists " + std::to_string(k) + " values for " + std::to_string(n) + " levels",
                path);
    }
    return {};
}

Result<IblFiles> loadIblFiles(const std::string& cube_path, const std::string& lut_path) {
    auto cube = readKtx2CubeFile(cube_path);
    if (!cube) return cube.error();
    if (Status st = checkLevelRoughness(*cube, cube_path); !st) return st.error();
    auto lut = readImage(lut_path);
    if (!lut) return lut.error();
    auto kind = lut->info.string_attributes.find("probe:lut");
    if (kind != lut->info.string_attributes.end() && kind->second != "ggx")
        return makeError(ErrorCode::InputInvalid,
                         "BRDF table of kind " + kind->second + "; the split-sum shading reads the ggx table (A, B)",
                         lut_path);
    return IblFiles{std::move(*cube), std::move(*lut)};
}

Result<IblTextures> IblTextures::create(const std::vector<KtxCubeLevel>& levels, const Image& lut) {
    if (levels.empty()) return makeError(ErrorCode::InputInvalid, "the cube has no level");
    if (lut.width <= 0 || lut.height <= 0) return makeError(ErrorCode::InputInvalid, "empty BRDF table");
    IblTextures t;
    t.m_levels = int(levels.size());
    glGenTextures(1, &t.m_cube);
    glBindTexture(GL_TEXTURE_CUBE_MAP, t.m_cube);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (int k = 0; k < t.m_levels; ++k) {
        const KtxCubeLevel& l = levels[size_t(k)];
        const size_t face = size_t(l.size) * l.size * 3;
        for (int f = 0; f < 6; ++f)
            glTexImage2D(GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f), k, GL_RGB32F, l.size, l.size, 0, GL_RGB, GL_FLOAT,
                         l.rgb.data() + face * size_t(f));
    }
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_BASE_LEVEL, 0);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAX_LEVEL, t.m_levels - 1);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTexParameteri(GL_TEXTURE_CUBE_MAP, w, GL_CLAMP_TO_EDGE);
    glDisable(GL_TEXTURE_CUBE_MAP_SEAMLESS);

    glGenTextures(1, &t.m_lut);
    glBindTexture(GL_TEXTURE_2D, t.m_lut);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, lut.width, lut.height, 0, GL_RGB, GL_FLOAT, lut.rgb.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
}

IblTextures::IblTextures(IblTextures&& o) noexcept : m_cube(o.m_cube), m_lut(o.m_lut), m_levels(o.m_levels) {
    o.m_cube = o.m_lut = 0;
}

IblTextures::~IblTextures() {
    if (m_cube) glDeleteTextures(1, &m_cube);
    if (m_lut) glDeleteTextures(1, &m_lut);
}

void IblTextures::bind(int cube_unit, int lut_unit) const {
    glActiveTexture(GLenum(GL_TEXTURE0 + cube_unit));
    glBindTexture(GL_TEXTURE_CUBE_MAP, m_cube);
    glActiveTexture(GLenum(GL_TEXTURE0 + lut_unit));
    glBindTexture(GL_TEXTURE_2D, m_lut);
}

Result<IblSphereImages> renderIblSphere(const IblTextures& ibl, const ShLighting* sh, const IblMaterial& m, int size) {
    auto prog = GlProgram::build("sphere.vert", "sphere_ibl.frag");
    if (!prog) return prog.error();
    GlTarget target(size, size, {GL_RGBA32F, GL_RGBA32F});
    if (!target.complete()) return makeError(ErrorCode::InvalidArgument, "RGBA32F framebuffer incomplete");
    target.clear({glm::vec4(0.0f), glm::vec4(0.0f)});
    prog->use();
    ibl.bind(0, 1);
    prog->set("u_radiance", 0);
    prog->set("u_lut", 1);
    prog->set("u_levels", float(ibl.levels()));
    prog->set("u_view_dir", glm::vec3(0.0f, 0.0f, 1.0f));
    prog->set("u_base_color", m.base_color);
    prog->set("u_metallic", m.metallic);
    prog->set("u_roughness", m.roughness);
    prog->set("u_has_sh", sh ? 1 : 0);
    ShLighting none;
    const ShLighting& l = sh ? *sh : none;
    prog->set("u_sh_r", lightingMatrix(l, 0));
    prog->set("u_sh_g", lightingMatrix(l, 1));
    prog->set("u_sh_b", lightingMatrix(l, 2));
    drawUnitSphere(*prog, {0, 0, 1}, {0, 1, 0});
    std::string err = glErrorString();
    if (!err.empty()) return makeError(ErrorCode::InvalidArgument, "IBL sphere render: " + err);
    IblSphereImages out;
    out.size = size;
    out.normal = target.read(0, 4);
    out.radiance = target.read(1, 4);
    return out;
}

Result<RgbImage> renderSpecularSheet(const IblTextures& ibl, const ShLighting* sh, const SpecularSheetOptions& opt,
                                     double& ev_used) {
    const int s = opt.panel, cols = std::max(2, opt.columns), pad = std::max(8, s / 16), title = 20;
    const int width = pad + cols * (s + pad) + 80, height = pad + 2 * title + 2 * (title + s + pad) + 14;
    RgbImage img(width, height, glm::vec3(0.0f));
    img.display.assign(size_t(width) * height, 1);
    Canvas canvas(img);
    const glm::vec3 kBg(0.02f), kText(0.9f);
    canvas.fill(0, 0, width, height, kBg);
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "split-sum IBL: %d cube levels (roughness k/%d), base colour (%.2f, %.2f, %.2f), %s; seen from +Z",
                  ibl.levels(), std::max(1, ibl.levels() - 1), opt.base_color.r, opt.base_color.g, opt.base_color.b,
                  sh ? "diffuse from the SH" : "no diffuse (no --sh)");
    canvas.text(pad, pad + 4, buf, kText, 1);

    struct Panel {
        IblSphereImages px;
        int x, y;
    };
    std::vector<Panel> panels;
    double sum = 0.0;
    long long n = 0;
    for (int row = 0; row < 2; ++row) {
        const int y = pad + 2 * title + row * (title + s + pad) + title;
        canvas.text(pad, y - title + 4, row == 0 ? "metallic 0" : "metallic 1", kText, 1);
        for (int c = 0; c < cols; ++c) {
            IblMaterial m{opt.base_color, float(row), float(c) / float(cols - 1)};
            auto px = renderIblSphere(ibl, sh, m, s);
            if (!px) return px.error();
            const int x = pad + c * (s + pad);
            std::snprintf(buf, sizeof buf, "roughness %.2f", double(m.roughness));
            if (row == 0) canvas.text(x, pad + title + 4, buf, kText, 1);
            for (size_t i = 0; i < size_t(s) * s; ++i)
                if (px->radiance[i * 4 + 3] == 1.0f) {
                    sum += 0.2126 * px->radiance[i * 4] + 0.7152 * px->radiance[i * 4 + 1] +
                           0.0722 * px->radiance[i * 4 + 2];
                    ++n;
                }
            panels.push_back({std::move(*px), x, y});
        }
    }
    const double mean = n ? sum / double(n) : 0.0;
    ev_used = opt.ev ? *opt.ev : (mean > 0 ? std::log2(0.18 / mean) : 0.0);
    for (const Panel& p : panels)
        for (int y = 0; y < s; ++y)
            for (int x = 0; x < s; ++x) {
                const size_t i = size_t(y) * s + x;
                if (p.px.radiance[i * 4 + 3] != 1.0f) continue;
                canvas.hdr(p.x + x, p.y + y,
                           glm::vec3(p.px.radiance[i * 4], p.px.radiance[i * 4 + 1], p.px.radiance[i * 4 + 2]));
            }
    std::snprintf(buf, sizeof buf, "PNG exposure EV %+.2f", ev_used);
    canvas.text(pad, height - 14, buf, kText, 1);
    return img;
}

}  // namespace probe::view
