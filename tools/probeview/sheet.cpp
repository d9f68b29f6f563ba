// SPDX-License-Identifier: Apache-2.0
#include "sheet.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <probe/irradiance.h>
#include <probe/sun.h>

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
        exact_at = exactIrradiance(*samples, normals, opt.exec);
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

namespace {

// The per-pixel irradiances E of the sheet's spheres and their errors, s x s pixels, row 0 on top;
// `rel*` < 0 where the sphere does not cover the pixel.
struct SheetPixels {
    std::vector<unsigned char> covered;
    std::vector<glm::dvec3> sh, sh_sun, exact;
    std::vector<double> rel_sh, rel_sun;
};

// Relative error of luminance rel = |A - B| / max(|B|, eps) (docs/conventions.md#errors-where-values-reach-zero)
// at every covered pixel: into rel, with its mean and maximum.
SheetError relativeErrors(const SheetPixels& p, const std::vector<glm::dvec3>& a, double eps,
                          std::vector<double>& rel) {
    SheetError e;
    long long n = 0;
    double sum = 0.0;
    rel.assign(a.size(), -1.0);
    for (size_t i = 0; i < a.size(); ++i) {
        if (!p.covered[i]) continue;
        const double b = luminance(p.exact[i]);
        rel[i] = std::abs(luminance(a[i]) - b) / std::max(std::abs(b), eps);
        sum += rel[i];
        e.max_rel = std::max(e.max_rel, rel[i]);
        ++n;
    }
    e.mean_rel = n ? sum / double(n) : 0.0;
    return e;
}

// A sphere panel of white Lambertian radiance L = E / pi (scene-linear) or of errors (false
// colour, log scale 1e-4 .. 1).
void drawSphere(Canvas& canvas, int x0, int y0, int s, const SheetPixels& p, const std::vector<glm::dvec3>* e,
                const std::vector<double>* rel) {
    constexpr double kLogMin = -4.0, kLogMax = 0.0;
    for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x) {
            size_t i = size_t(y) * s + x;
            if (!p.covered[i]) continue;
            if (e) canvas.hdr(x0 + x, y0 + y, glm::vec3((*e)[i] / std::numbers::pi));
            if (!rel) continue;
            double t = (std::log10(std::max((*rel)[i], 1e-12)) - kLogMin) / (kLogMax - kLogMin);
            canvas.set(x0 + x, y0 + y, falseColor(float(std::clamp(t, 0.0, 1.0))));
        }
}

// The environment panel (2s x s, glTF lat-long) at (x0, y0).
void drawEnvironment(Canvas& canvas, int x0, int y0, int s, const Image& env, const EnvLayout& layout) {
    const double pi = std::numbers::pi;
    for (int y = 0; y < s; ++y)
        for (int x = 0; x < 2 * s; ++x) {
            double theta = pi * (y + 0.5) / s, phi = 2 * pi * ((x + 0.5) / (2 * s) - 0.5);
            glm::dvec3 d(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
            canvas.hdr(x0 + x, y0 + y, glm::vec3(sampleEnv(env, layout, d)));
        }
}

// The notes beside the environment panel: frame, shading, exposure and the errors.
void drawNotes(Canvas& canvas, int tx, int ty, bool from_map, bool have_exact, const SheetStats& stats,
               const glm::vec3& kText) {
    char buf[256];
    canvas.text(tx, ty, "spheres seen from +Z, up +Y", kText, 1);
    canvas.text(tx, ty + 14, "white Lambertian: L = E/pi", kText, 1);
    std::snprintf(buf, sizeof buf, "PNG exposure EV %+.2f", stats.ev);
    canvas.text(tx, ty + 28, buf, kText, 1);
    if (!have_exact) {
        canvas.text(tx, ty + 50, "no exact irradiance (--no-exact)", kText, 1);
        return;
    }
    const char* what = stats.has_sun ? "SH alone" : "SH";
    if (from_map)
        std::snprintf(buf, sizeof buf, "%s vs exact (--exact map), luminance:", what);
    else
        std::snprintf(buf, sizeof buf, "%s vs exact (computed, prefilter %d), luminance:", what, stats.prefilter);
    canvas.text(tx, ty + 50, buf, kText, 1);
    std::snprintf(buf, sizeof buf, "  mean rel %.3g   max rel %.3g", stats.sh.mean_rel, stats.sh.max_rel);
    canvas.text(tx, ty + 64, buf, kText, 1);
    if (!stats.has_sun) return;
    canvas.text(tx, ty + 84, "SH + sun vs exact, luminance:", kText, 1);
    std::snprintf(buf, sizeof buf, "  mean rel %.3g   max rel %.3g", stats.sh_sun.mean_rel, stats.sh_sun.max_rel);
    canvas.text(tx, ty + 98, buf, kText, 1);
}

}  // namespace

std::string sheetNote(const SheetStats& stats) {
    char buf[320];
    if (!stats.has_sun)
        std::snprintf(buf, sizeof buf, "SH vs exact on %lld sphere pixels: mean rel %.6g, max rel %.6g", stats.pixels,
                      stats.sh.mean_rel, stats.sh.max_rel);
    else
        std::snprintf(buf, sizeof buf,
                      "SH alone vs exact on %lld sphere pixels: mean rel %.6g, max rel %.6g; SH + sun vs exact: "
                      "mean rel %.6g, max rel %.6g",
                      stats.pixels, stats.sh.mean_rel, stats.sh.max_rel, stats.sh_sun.mean_rel, stats.sh_sun.max_rel);
    return buf;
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
    SheetPixels p;
    p.covered.assign(n_px, 0);
    std::vector<size_t> covered_px;
    std::vector<glm::dvec3> normals;
    for (size_t i = 0; i < n_px; ++i)
        if (sphere->normal[i * 4 + 3] == 1.0f) {
            p.covered[i] = 1;
            covered_px.push_back(i);
            normals.emplace_back(sphere->normal[i * 4], sphere->normal[i * 4 + 1], sphere->normal[i * 4 + 2]);
        }
    const bool have_exact = exact != nullptr || opt.compute_exact;
    std::vector<glm::dvec3> exact_at(normals.size(), glm::dvec3(0.0));
    double eps = 0.0;
    if (Status st = exactAtNormals(env, env_layout, sh, exact, exact_layout, opt, normals, exact_at, eps, stats); !st)
        return st.error();

    // Per pixel: SH sphere (with a sun: the residual's SH alone), SH + the sun's disc
    // (libprobe's sunIrradiance, docs/sun.md#irradiance-of-the-disc), exact sphere, errors.
    stats.has_sun = sh.sun.has_value();
    p.sh.assign(n_px, glm::dvec3(0.0));
    p.exact.assign(n_px, glm::dvec3(0.0));
    if (stats.has_sun) p.sh_sun.assign(n_px, glm::dvec3(0.0));
    double sum_rad = 0.0;
    for (size_t k = 0; k < covered_px.size(); ++k) {
        size_t i = covered_px[k];
        glm::dvec3 e(sphere->e_matrices[i * 4], sphere->e_matrices[i * 4 + 1], sphere->e_matrices[i * 4 + 2]);
        p.sh[i] = e;
        if (stats.has_sun) p.sh_sun[i] = e + sunIrradiance(*sh.sun, normals[k]);
        p.exact[i] = exact_at[k];
        sum_rad += luminance(stats.has_sun ? p.sh_sun[i] : p.sh[i]) / pi;  // white Lambertian: L_out = E / pi
    }
    const long long covered = (long long)covered_px.size();
    if (have_exact) {
        stats.sh = relativeErrors(p, p.sh, eps, p.rel_sh);
        if (stats.has_sun) stats.sh_sun = relativeErrors(p, p.sh_sun, eps, p.rel_sun);
    }
    stats.pixels = have_exact ? covered : 0;
    const double mean_rad = covered ? sum_rad / double(covered) : 1.0;
    stats.ev = opt.ev ? *opt.ev : (mean_rad > 0 ? std::log2(0.18 / mean_rad) : 0.0);

    // Compose: row 1 the environment (2 panels wide) and the numbers; row 2 the spheres (SH,
    // exact, error; with a sun SH alone, SH + sun, exact) and the scale bar; with a sun, row 3 the
    // errors under the SH spheres.
    const int bar_w = s / 2;
    const int width = pad + 3 * (s + pad) + bar_w + 48 + pad;
    const int height = pad + title + s + pad + title + s + pad + (stats.has_sun ? title + s + pad : 0);
    RgbImage img(width, height, glm::vec3(0.0f));
    img.display.assign(size_t(width) * height, 1);  // background and labels: display-referred
    Canvas canvas(img);
    const glm::vec3 kBg(0.02f), kText(0.9f);
    canvas.fill(0, 0, width, height, kBg);

    const int ex = pad, ey = pad + title;
    canvas.text(ex, pad + 4, "environment (glTF lat-long: centre +X, top +Y)", kText, 1);
    drawEnvironment(canvas, ex, ey, s, env, env_layout);
    drawNotes(canvas, ex + 2 * s + pad * 2, ey + 4, exact != nullptr, have_exact, stats, kText);

    const int sy = ey + s + pad + title;
    const int col[3] = {pad, pad + (s + pad), pad + 2 * (s + pad)};
    const std::vector<glm::dvec3>* ex_rad = have_exact ? &p.exact : nullptr;
    const char* ex_label = have_exact ? "exact irradiance" : "exact: (none)";
    if (!stats.has_sun) {
        canvas.text(col[0], sy - title + 4, "SH: n^T M n", kText, 1);
        canvas.text(col[1], sy - title + 4, ex_label, kText, 1);
        canvas.text(col[2], sy - title + 4, "relative error", kText, 1);
        drawSphere(canvas, col[0], sy, s, p, &p.sh, nullptr);
        drawSphere(canvas, col[1], sy, s, p, ex_rad, nullptr);
        if (have_exact) drawSphere(canvas, col[2], sy, s, p, nullptr, &p.rel_sh);
        drawScaleBar(canvas, pad + 3 * (s + pad), sy, bar_w / 3, s, title, kText);
        return img;
    }
    canvas.text(col[0], sy - title + 4, "SH alone (residual)", kText, 1);
    canvas.text(col[1], sy - title + 4, "SH + sun (disc)", kText, 1);
    canvas.text(col[2], sy - title + 4, ex_label, kText, 1);
    drawSphere(canvas, col[0], sy, s, p, &p.sh, nullptr);
    drawSphere(canvas, col[1], sy, s, p, &p.sh_sun, nullptr);
    drawSphere(canvas, col[2], sy, s, p, ex_rad, nullptr);
    if (!have_exact) return img;
    const int ry = sy + s + pad + title;
    canvas.text(col[0], ry - title + 4, "rel. error, SH alone", kText, 1);
    canvas.text(col[1], ry - title + 4, "rel. error, SH + sun", kText, 1);
    drawSphere(canvas, col[0], ry, s, p, nullptr, &p.rel_sh);
    drawSphere(canvas, col[1], ry, s, p, nullptr, &p.rel_sun);
    drawScaleBar(canvas, col[2], ry, bar_w / 3, s, title, kText);
    return img;
}

}  // namespace probe::view
