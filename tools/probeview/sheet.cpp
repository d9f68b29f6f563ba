// SPDX-License-Identifier: Apache-2.0
#include "sheet.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <probe/irradiance.h>

#include "draw2d.h"
#include "sphere_render.h"

namespace probe::view {

glm::dvec3 sampleEnv(const Image& img, const EnvLayout& layout, const glm::dvec3& d) {
    int image = 0;
    double x = 0, y = 0;
    if (!directionToPixel(layout, d, image, x, y)) return glm::dvec3(0.0);
    const int w = img.width, h = img.height;
    const bool wrap = layout.layout == Layout::LatLong;
    double fx = x - 0.5, fy = std::clamp(y - 0.5, 0.0, double(h - 1));
    int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    double tx = fx - x0, ty = fy - y0;
    auto px = [&](int xi, int yi) {
        if (wrap)
            xi = ((xi % w) + w) % w;
        else
            xi = std::clamp(xi, 0, w - 1);
        yi = std::clamp(yi, 0, h - 1);
        size_t i = (size_t(yi) * w + xi) * 3;
        return glm::dvec3(img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]);
    };
    return glm::mix(glm::mix(px(x0, y0), px(x0 + 1, y0), tx), glm::mix(px(x0, y0 + 1), px(x0 + 1, y0 + 1), tx), ty);
}

static double luminance(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// The false-colour scale bar of the relative error (1e-4 .. 1) at (bx, sy), bw x s pixels.
static void drawScaleBar(Canvas& canvas, int bx, int sy, int bw, int s, int title, const glm::vec3& text_colour) {
    for (int y = 0; y < s; ++y) {
        float t = 1.0f - (y + 0.5f) / s;
        canvas.fill(bx, sy + y, bw, 1, falseColor(t));
    }
    for (int k = 0; k <= 4; ++k) {
        int y = sy + int(std::lround((1.0 - k / 4.0) * (s - 1)));
        canvas.fill(bx + bw, y, 4, 1, text_colour);
        const char* labels[5] = {"1e-4", "1e-3", "1e-2", "1e-1", "1"};
        canvas.text(bx + bw + 6, std::clamp(y - 3, sy, sy + s - 8), labels[k], text_colour, 1);
    }
    canvas.text(bx, sy - title + 4, "rel", text_colour, 1);
}

// The exact irradiance B at each normal, and the epsilon of
// docs/conventions.md#errors-where-values-reach-zero: sampled from the --exact map, or computed
// here by libprobe's exact cosine convolution of the environment (prefiltered to at most ~64k
// samples, keeping bright texels). Neither: exact_at and eps stay as they are.
static Status exactAtNormals(const Image& env, const EnvLayout& env_layout, const ShLighting& sh, const Image* exact,
                             const EnvLayout* exact_layout, const SheetOptions& opt,
                             const std::vector<glm::dvec3>& normals, std::vector<glm::dvec3>& exact_at, double& eps,
                             SheetStats& stats) {
    if (exact) {
        // Mean |B| over the exact map (solid-angle weighted) for the epsilon of
        // docs/conventions.md#errors-where-values-reach-zero.
        double sum = 0.0, omega = 0.0;
        for (int j = 0; j < exact->height; ++j)
            for (int i = 0; i < exact->width; ++i) {
                TexelGeometry g = texelGeometry(*exact_layout, 0, i, j);
                size_t k = (size_t(j) * exact->width + i) * 3;
                sum += g.solid_angle *
                       std::abs(luminance(glm::dvec3(exact->rgb[k], exact->rgb[k + 1], exact->rgb[k + 2])));
                omega += g.solid_angle;
            }
        eps = omega > 0 ? 1e-3 * sum / omega : 0.0;
        for (size_t k = 0; k < normals.size(); ++k) exact_at[k] = sampleEnv(*exact, *exact_layout, normals[k]);
    } else if (opt.compute_exact) {
        ExactOptions eo;
        eo.transform = sh.transform;
        long long texels = (long long)env.width * env.height;
        eo.prefilter = std::max(1, int(std::ceil(std::sqrt(double(texels) / 65536.0))));
        stats.prefilter = eo.prefilter;
        auto samples = cosineSamples(env_layout, env.rgb.data(), eo);
        if (!samples) return samples.error();
        exact_at = exactIrradiance(*samples, normals);
        // epsilon from the mean over a 64x32 glTF lat-long of directions (solid-angle weighted)
        std::vector<glm::dvec3> dirs;
        std::vector<double> omegas;
        layoutDirections(EnvLayout{Layout::LatLong, LatLongConvention::Gltf, 64, 32}, dirs, omegas);
        std::vector<glm::dvec3> e = exactIrradiance(*samples, dirs);
        double sum = 0.0, omega = 0.0;
        for (size_t k = 0; k < e.size(); ++k) sum += omegas[k] * std::abs(luminance(e[k])), omega += omegas[k];
        eps = omega > 0 ? 1e-3 * sum / omega : 0.0;
    }
    return {};
}

Result<RgbImage> renderSheet(const Image& env, const EnvLayout& env_layout, const ShLighting& sh, const Image* exact,
                             const EnvLayout* exact_layout, const SheetOptions& opt, SheetStats& stats) {
    const int s = opt.panel, pad = std::max(8, s / 16), title = 20;
    const double pi = std::numbers::pi;
    if (env.width <= 0 || env.height <= 0) return makeError(ErrorCode::InputInvalid, "empty environment image");

    // GL: the sphere seen from +Z (normal, E from the matrices).
    auto sphere = renderIrradianceSphere(sh, s);
    if (!sphere) return sphere.error();

    // The exact irradiance B at each covered pixel's normal: sampled from the --exact map, or
    // computed here by libprobe's exact cosine convolution of the environment (prefiltered to at
    // most ~64k samples, keeping bright texels).
    const size_t n_px = size_t(s) * s;
    std::vector<size_t> covered_px;
    std::vector<glm::dvec3> normals;
    for (size_t i = 0; i < n_px; ++i)
        if (sphere->normal[i * 4 + 3] == 1.0f) {
            covered_px.push_back(i);
            normals.emplace_back(sphere->normal[i * 4], sphere->normal[i * 4 + 1], sphere->normal[i * 4 + 2]);
        }
    const bool have_exact = exact != nullptr || opt.compute_exact;
    std::vector<glm::dvec3> exact_at(normals.size(), glm::dvec3(0.0));
    double eps = 0.0;
    if (Status st = exactAtNormals(env, env_layout, sh, exact, exact_layout, opt, normals, exact_at, eps, stats); !st)
        return st.error();

    // Per pixel: SH sphere, exact sphere, relative error.
    std::vector<glm::dvec3> sh_rad(n_px, glm::dvec3(0.0)), ex_rad(n_px, glm::dvec3(0.0));
    std::vector<double> rel(n_px, -1.0);
    double sum_rad = 0.0, sum_rel = 0.0, max_rel = 0.0;
    long long covered = 0;
    for (size_t k = 0; k < covered_px.size(); ++k) {
        size_t i = covered_px[k];
        glm::dvec3 e(sphere->e_matrices[i * 4], sphere->e_matrices[i * 4 + 1], sphere->e_matrices[i * 4 + 2]);
        sh_rad[i] = e / pi;  // white Lambertian: L_out = E / pi
        sum_rad += luminance(sh_rad[i]);
        ++covered;
        if (have_exact) {
            glm::dvec3 b = exact_at[k];
            ex_rad[i] = b / pi;
            double r = std::abs(luminance(e) - luminance(b)) / std::max(std::abs(luminance(b)), eps);
            rel[i] = r;
            sum_rel += r;
            max_rel = std::max(max_rel, r);
        }
    }
    stats.pixels = have_exact ? covered : 0;
    stats.mean_rel = covered && have_exact ? sum_rel / covered : 0.0;
    stats.max_rel = max_rel;
    const double mean_rad = covered ? sum_rad / covered : 1.0;
    stats.ev = opt.ev ? *opt.ev : (mean_rad > 0 ? std::log2(0.18 / mean_rad) : 0.0);

    // Compose: row 1 the environment (2 panels wide) and the numbers; row 2 the three spheres and
    // the scale bar.
    const int bar_w = s / 2;
    const int width = pad + 3 * (s + pad) + bar_w + 48 + pad;
    const int height = pad + title + s + pad + title + s + pad;
    RgbImage img(width, height, glm::vec3(0.0f));
    img.display.assign(size_t(width) * height, 1);  // background and labels: display-referred
    Canvas canvas(img);
    const glm::vec3 kBg(0.02f), kText(0.9f);
    canvas.fill(0, 0, width, height, kBg);

    // Environment panel.
    const int ex = pad, ey = pad + title;
    canvas.text(ex, pad + 4, "environment (glTF lat-long: centre +X, top +Y)", kText, 1);
    for (int y = 0; y < s; ++y)
        for (int x = 0; x < 2 * s; ++x) {
            double theta = pi * (y + 0.5) / s, phi = 2 * pi * ((x + 0.5) / (2 * s) - 0.5);
            glm::dvec3 d(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
            canvas.hdr(ex + x, ey + y, glm::vec3(sampleEnv(env, env_layout, d)));
        }
    char buf[256];
    int tx = ex + 2 * s + pad * 2, ty = ey + 4;
    std::snprintf(buf, sizeof buf, "spheres seen from +Z, up +Y");
    canvas.text(tx, ty, buf, kText, 1);
    std::snprintf(buf, sizeof buf, "white Lambertian: L = E/pi");
    canvas.text(tx, ty + 14, buf, kText, 1);
    std::snprintf(buf, sizeof buf, "PNG exposure EV %+.2f", stats.ev);
    canvas.text(tx, ty + 28, buf, kText, 1);
    if (have_exact) {
        if (exact)
            std::snprintf(buf, sizeof buf, "SH vs exact (--exact map), luminance:");
        else
            std::snprintf(buf, sizeof buf, "SH vs exact (computed, prefilter %d), luminance:", stats.prefilter);
        canvas.text(tx, ty + 50, buf, kText, 1);
        std::snprintf(buf, sizeof buf, "  mean rel %.3g   max rel %.3g", stats.mean_rel, stats.max_rel);
        canvas.text(tx, ty + 64, buf, kText, 1);
    } else {
        canvas.text(tx, ty + 50, "no exact irradiance (--no-exact)", kText, 1);
    }

    // Spheres.
    const int sy = ey + s + pad + title;
    const int col[3] = {pad, pad + (s + pad), pad + 2 * (s + pad)};
    canvas.text(col[0], sy - title + 4, "SH: n^T M n", kText, 1);
    canvas.text(col[1], sy - title + 4, have_exact ? "exact irradiance" : "exact: (none)", kText, 1);
    canvas.text(col[2], sy - title + 4, "relative error", kText, 1);
    constexpr double kLogMin = -4.0, kLogMax = 0.0;  // scale bar 1e-4 .. 1
    for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x) {
            size_t i = size_t(y) * s + x;
            if (sphere->normal[i * 4 + 3] != 1.0f) continue;
            canvas.hdr(col[0] + x, sy + y, glm::vec3(sh_rad[i]));
            if (!have_exact) continue;
            canvas.hdr(col[1] + x, sy + y, glm::vec3(ex_rad[i]));
            double t = (std::log10(std::max(rel[i], 1e-12)) - kLogMin) / (kLogMax - kLogMin);
            canvas.set(col[2] + x, sy + y, falseColor(float(std::clamp(t, 0.0, 1.0))));
        }
    drawScaleBar(canvas, pad + 3 * (s + pad), sy, bar_w / 3, s, title, kText);
    return img;
}

}  // namespace probe::view
