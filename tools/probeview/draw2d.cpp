// SPDX-License-Identifier: Apache-2.0
#include "draw2d.h"

#include <algorithm>
#include <cmath>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

namespace probe::view {

static float srgbToLinear(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

glm::vec3 falseColor(float t) {
    t = std::clamp(t, 0.0f, 1.0f);
    // Turbo polynomial approximation (Anton Mikhailov, Apache-2.0), sRGB-encoded output.
    const glm::vec4 kRed(0.13572138f, 4.61539260f, -42.66032258f, 132.13108234f);
    const glm::vec4 kGreen(0.09140261f, 2.19418839f, 4.84296658f, -14.18503333f);
    const glm::vec4 kBlue(0.10667330f, 12.64194608f, -60.58204836f, 110.36276771f);
    const glm::vec2 kRed2(-152.94239396f, 59.28637943f);
    const glm::vec2 kGreen2(4.27729857f, 2.82956604f);
    const glm::vec2 kBlue2(-89.90310912f, 27.34824973f);
    glm::vec4 v4(1.0f, t, t * t, t * t * t);
    glm::vec2 v2 = glm::vec2(v4.z, v4.w) * v4.z;
    glm::vec3 srgb(glm::dot(v4, kRed) + glm::dot(v2, kRed2), glm::dot(v4, kGreen) + glm::dot(v2, kGreen2),
                   glm::dot(v4, kBlue) + glm::dot(v2, kBlue2));
    return {srgbToLinear(srgb.r), srgbToLinear(srgb.g), srgbToLinear(srgb.b)};
}

void Canvas::set(int x, int y, const glm::vec3& c) {
    if (x < 0 || y < 0 || x >= m_img.width || y >= m_img.height) return;
    m_img.set(x, y, c);
    if (!m_img.display.empty()) m_img.display[size_t(y) * m_img.width + x] = 1;
}

void Canvas::hdr(int x, int y, const glm::vec3& c) {
    if (x < 0 || y < 0 || x >= m_img.width || y >= m_img.height) return;
    m_img.set(x, y, c);
    if (!m_img.display.empty()) m_img.display[size_t(y) * m_img.width + x] = 0;
}

void Canvas::fill(int x, int y, int w, int h, const glm::vec3& c) {
    for (int j = y; j < y + h; ++j)
        for (int i = x; i < x + w; ++i) set(i, j, c);
}

void Canvas::text(int x, int y, const std::string& s, const glm::vec3& c, int scale) {
    std::vector<char> str(s.begin(), s.end());
    str.push_back('\0');
    std::vector<char> buf(270 * (s.size() + 1) + 1024);
    int quads = stb_easy_font_print(0.0f, 0.0f, str.data(), nullptr, buf.data(), int(buf.size()));
    // Each quad: 4 vertices of (x, y, z float, rgba8) = 16 bytes; axis-aligned rectangles.
    for (int q = 0; q < quads; ++q) {
        const float* v0 = reinterpret_cast<const float*>(buf.data() + q * 64);
        const float* v2 = reinterpret_cast<const float*>(buf.data() + q * 64 + 32);
        int x0 = int(std::lround(v0[0] * scale)), y0 = int(std::lround(v0[1] * scale));
        int x1 = int(std::lround(v2[0] * scale)), y1 = int(std::lround(v2[1] * scale));
        fill(x + std::min(x0, x1), y + std::min(y0, y1), std::abs(x1 - x0), std::abs(y1 - y0), c);
    }
}

}  // namespace probe::view
