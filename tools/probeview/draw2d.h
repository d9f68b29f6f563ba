// SPDX-License-Identifier: Apache-2.0
// Minimal 2-D drawing on an RgbImage for the sheet: rectangles, stb_easy_font text, the turbo
// false-colour map.
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "image_out.h"

namespace probe::view {

/// Turbo colour map (Mikhailov 2019, Google; the published polynomial fit), t in [0, 1], as
/// display-referred linear RGB (sRGB-decoded, so the PNG shows the published colours).
glm::vec3 falseColor(float t);

class Canvas {
public:
    explicit Canvas(RgbImage& img) : m_img(img) {}
    /// A display-referred pixel (no tone map in PNG), colour linear in [0, 1].
    void set(int x, int y, const glm::vec3& c);
    /// A scene-linear pixel (exposure and tone map in PNG).
    void hdr(int x, int y, const glm::vec3& c);
    void fill(int x, int y, int w, int h, const glm::vec3& c);
    /// Text with stb_easy_font (about 7 px per line at scale 1), top-left at (x, y).
    void text(int x, int y, const std::string& s, const glm::vec3& c, int scale);

private:
    RgbImage& m_img;
};

}  // namespace probe::view
