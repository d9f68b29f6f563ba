// SPDX-License-Identifier: Apache-2.0
#include "image_out.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <stb_image_write.h>

#include <probe/image_io.h>

namespace probe::view {

glm::vec3 pbrNeutral(glm::vec3 c) {
    // Khronos PBR Neutral, reference implementation constants.
    constexpr float kStartCompression = 0.8f - 0.04f;
    constexpr float kDesaturation = 0.15f;
    float x = std::min(c.r, std::min(c.g, c.b));
    float offset = x < 0.08f ? x - 6.25f * x * x : 0.04f;
    c -= offset;
    float peak = std::max(c.r, std::max(c.g, c.b));
    if (peak < kStartCompression) return c;
    constexpr float d = 1.0f - kStartCompression;
    float new_peak = 1.0f - d * d / (peak + d - kStartCompression);
    c *= new_peak / peak;
    float g = 1.0f - 1.0f / (kDesaturation * (peak - new_peak) + 1.0f);
    return glm::mix(c, glm::vec3(new_peak), g);
}

float srgbOetf(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

static std::string lowerExt(const std::string& path) {
    auto dot = path.find_last_of('.');
    std::string e = dot == std::string::npos ? "" : path.substr(dot);
    for (char& ch : e) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    return e;
}

Result<OutputKind> outputKind(const std::string& path) {
    if (path == "-") return OutputKind::Png;  // standard output: the tone-mapped PNG (docs/probeview.md#output)
    std::string e = lowerExt(path);
    if (e == ".png") return OutputKind::Png;
    if (e == ".exr") return OutputKind::Exr;
    return makeError(ErrorCode::InvalidArgument,
                     "output must end in .png (tone-mapped) or .exr (linear), or be - (a PNG on standard output)",
                     path);
}

Status writeRendered(const std::string& path, const RgbImage& img, double ev,
                     const std::vector<std::pair<std::string, std::string>>& exr_attributes,
                     const std::vector<std::string>& inputs) {
    auto kind = outputKind(path);
    if (!kind) return kind.error();
    if (*kind == OutputKind::Exr) {
        ExrImage exr;
        exr.width = img.width;
        exr.height = img.height;
        exr.channel_names = {"R", "G", "B"};
        exr.data.assign(3, std::vector<float>(size_t(img.width) * img.height));
        for (size_t i = 0; i < size_t(img.width) * img.height; ++i)
            for (int c = 0; c < 3; ++c) exr.data[size_t(c)][i] = img.rgb[i * 3 + size_t(c)];
        for (const auto& [k, v] : exr_attributes) exr.string_attributes[k] = v;
        return writeExrAtomic(path, exr, inputs);
    }
    const float scale = float(std::exp2(ev));
    std::vector<unsigned char> px(size_t(img.width) * img.height * 3);
    for (size_t i = 0; i < size_t(img.width) * img.height; ++i) {
        glm::vec3 c(img.rgb[i * 3], img.rgb[i * 3 + 1], img.rgb[i * 3 + 2]);
        if (img.display.empty() || !img.display[i]) c = pbrNeutral(glm::max(c * scale, glm::vec3(0.0f)));
        for (int k = 0; k < 3; ++k) px[i * 3 + size_t(k)] = (unsigned char)std::lround(srgbOetf(c[k]) * 255.0f);
    }
    AtomicFileSet files;
    files.setInputs(inputs);
    std::string tmp = files.add(path);
    if (!stbi_write_png(tmp.c_str(), img.width, img.height, 3, px.data(), img.width * 3))
        return makeError(ErrorCode::OutputFailed, "cannot write the PNG (directory missing or not writable?)", path);
    return files.commit();
}

}  // namespace probe::view
