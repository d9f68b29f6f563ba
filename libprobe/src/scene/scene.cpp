// SPDX-License-Identifier: Apache-2.0
// Scene helpers independent of the file format: light kinds, alpha sampling and coverage
// (docs/shadowbake.md#scene).
#include <probe/scene.h>

#include <algorithm>
#include <cmath>

namespace probe {

const char* lightKindName(LightKind kind) {
    switch (kind) {
        case LightKind::Directional:
            return "directional";
        case LightKind::Point:
            return "point";
        case LightKind::Spot:
            return "spot";
    }
    return "directional";
}

std::optional<LightKind> parseLightKind(std::string_view name) {
    for (LightKind k : {LightKind::Directional, LightKind::Point, LightKind::Spot})
        if (name == lightKindName(k)) return k;
    return std::nullopt;
}

namespace {

int wrapIndex(long long i, int n, WrapMode mode) {
    switch (mode) {
        case WrapMode::ClampToEdge:
            return int(std::clamp<long long>(i, 0, n - 1));
        case WrapMode::MirroredRepeat: {
            const long long period = 2LL * n;
            const long long k = ((i % period) + period) % period;
            return int(k < n ? k : period - 1 - k);
        }
        case WrapMode::Repeat:
            break;
    }
    return int(((i % n) + n) % n);
}

}  // namespace

double sampleAlpha(const AlphaTexture& t, double u, double v) {
    if (t.width <= 0 || t.height <= 0) return 1.0;
    if (!std::isfinite(u) || !std::isfinite(v)) return 1.0;
    auto at = [&](long long i, long long j) {
        return double(
            t.alpha[std::size_t(wrapIndex(j, t.height, t.wrap_t)) * t.width + wrapIndex(i, t.width, t.wrap_s)]);
    };
    // texel centres at (i + 0.5)/W: the GL convention glTF follows
    const double x = u * t.width - 0.5, y = v * t.height - 0.5;
    if (t.mag_filter == TextureFilter::Nearest)
        return at((long long)std::floor(x + 0.5), (long long)std::floor(y + 0.5));
    const double fx = std::floor(x), fy = std::floor(y);
    const long long i0 = (long long)fx, j0 = (long long)fy;
    const double ax = x - fx, ay = y - fy;
    return (1 - ay) * ((1 - ax) * at(i0, j0) + ax * at(i0 + 1, j0)) +
           ay * ((1 - ax) * at(i0, j0 + 1) + ax * at(i0 + 1, j0 + 1));
}

bool alphaCovers(const Scene& scene, std::size_t tri, double b0, double b1, double b2) {
    const SceneTriangle& t = scene.triangles[tri];
    const SceneMaterial& m = scene.materials[t.material];
    if (m.alpha_mode != AlphaMode::Mask) return true;
    double a = m.base_alpha;
    if (m.texture >= 0 && t.uv >= 0) {
        const auto& uv = scene.uvs[std::size_t(t.uv)];
        const glm::dvec2 p = b0 * uv[0] + b1 * uv[1] + b2 * uv[2];
        a *= sampleAlpha(scene.textures[std::size_t(m.texture)], p.x, p.y);
    }
    return a >= m.alpha_cutoff;
}

}  // namespace probe
