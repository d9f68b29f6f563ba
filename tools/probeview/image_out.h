// SPDX-License-Identifier: Apache-2.0
// Display and file output of rendered images: PNG (x 2^EV, Khronos PBR Neutral tone map, sRGB
// OETF, 8 bit, through stb_image_write) or linear float EXR (probe::writeExrAtomic).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <probe/error.h>

namespace probe::view {

/// A linear RGB float image, row 0 on top.
struct RgbImage {
    int width = 0;
    int height = 0;
    std::vector<float> rgb;
    /// Optional, one per pixel: 1 where the value is already display-referred linear in [0, 1]
    /// (labels, false colours): PNG output skips exposure and tone map there, only the OETF.
    std::vector<unsigned char> display;
    RgbImage() = default;
    RgbImage(int w, int h, glm::vec3 fill = glm::vec3(0.0f)) : width(w), height(h), rgb(size_t(w) * h * 3) {
        for (size_t i = 0; i < size_t(w) * h; ++i)
            rgb[i * 3] = fill.r, rgb[i * 3 + 1] = fill.g, rgb[i * 3 + 2] = fill.b;
    }
    glm::vec3 at(int x, int y) const {
        size_t i = (size_t(y) * width + x) * 3;
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
    void set(int x, int y, const glm::vec3& c) {
        size_t i = (size_t(y) * width + x) * 3;
        rgb[i] = c.r, rgb[i + 1] = c.g, rgb[i + 2] = c.b;
    }
};

/// Khronos PBR Neutral tone mapping (https://github.com/KhronosGroup/ToneMapping, reference
/// GLSL ported to C++), for linear Rec.709 input already scaled by the exposure.
glm::vec3 pbrNeutral(glm::vec3 c);

/// The sRGB OETF (IEC 61966-2-1) of a linear value in [0, 1].
float srgbOetf(float x);

/// Output format from the file name: ".png" or ".exr" (case-insensitive).
enum class OutputKind { Png, Exr };
/// Errors: ErrorCode::InvalidArgument (other extensions; usage error).
Result<OutputKind> outputKind(const std::string& path);

/// Writes `img`: PNG as exp2(ev) * L -> pbrNeutral -> sRGB OETF -> 8 bit (display pixels: OETF only); EXR linear float
/// RGB (ev ignored) with the given string attributes. Atomic (temporary renamed at the end). Errors:
/// ErrorCode::OutputFailed.
/// `inputs`: the files of the run, which the output must not be (AtomicFileSet::setInputs()).
Status writeRendered(const std::string& path, const RgbImage& img, double ev,
                     const std::vector<std::pair<std::string, std::string>>& exr_attributes = {},
                     const std::vector<std::string>& inputs = {});

}  // namespace probe::view
