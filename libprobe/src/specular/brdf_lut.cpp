// SPDX-License-Identifier: Apache-2.0
// BRDF lookup tables for split-sum image-based lighting (docs/specular.md#lookup-tables---lut).
//
// This follows:
//   - B. Karis, "Real Shading in Unreal Engine 4", SIGGRAPH 2013: (A, B) with F0 A + B, the
//     Schlick-Smith G with k = alpha/2, GGX importance sampling and the Hammersley point set.
//   - E. Heitz, "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT
//     2014: the height-correlated Smith visibility of the multiscatter (Filament DFG) table.
//   - A. Estevez, C. Kulla, "Production Friendly Microfacet Sheen BRDF", 2017 (D_charlie) and
//     D. Neubelt, M. Pettineo, "Crafting a Next-Gen Material Pipeline for The Order: 1886", 2013
//     (the visibility V = 1 / (4 (n.l + n.v - n.l n.v))).
#include <probe/specular.h>

#include <cmath>

namespace probe {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Radical inverse in base 2 (Van der Corput): the second Hammersley coordinate.
double radicalInverse(unsigned i) {
    i = (i << 16u) | (i >> 16u);
    i = ((i & 0x55555555u) << 1u) | ((i & 0xAAAAAAAAu) >> 1u);
    i = ((i & 0x33333333u) << 2u) | ((i & 0xCCCCCCCCu) >> 2u);
    i = ((i & 0x0F0F0F0Fu) << 4u) | ((i & 0xF0F0F0F0u) >> 4u);
    i = ((i & 0x00FF00FFu) << 8u) | ((i & 0xFF00FF00u) >> 8u);
    return double(i) * (1.0 / 4294967296.0);
}

double schlickG1(double x, double k) { return x / (x * (1.0 - k) + k); }

// Height-correlated Smith visibility V = G / (4 n.l n.v) (Heitz 2014, eq. 99 for GGX).
double smithCorrelatedV(double nv, double nl, double a2) {
    const double gv = nl * std::sqrt(nv * nv * (1.0 - a2) + a2);
    const double gl = nv * std::sqrt(nl * nl * (1.0 - a2) + a2);
    return 0.5 / (gv + gl);
}

double charlieD(double alpha, double nh) {
    const double inv = 1.0 / alpha;
    const double sin2 = std::max(1.0 - nh * nh, 0.0);
    return (2.0 + inv) * std::pow(sin2, 0.5 * inv) / (2.0 * kPi);
}

glm::dvec2 ggxValue(BrdfLutKind kind, double nv, double alpha, int samples) {
    const glm::dvec3 v(std::sqrt(std::max(0.0, 1.0 - nv * nv)), 0.0, nv);
    const double a2 = alpha * alpha;
    double x = 0, y = 0;
    for (int i = 0; i < samples; ++i) {
        // GGX sample of h with pdf D(h) (n.h) (Karis 2013).
        const double u1 = (i + 0.5) / samples, u2 = radicalInverse(unsigned(i));
        const double phi = 2.0 * kPi * u1;
        const double ct = std::sqrt((1.0 - u2) / (1.0 + (a2 - 1.0) * u2)), st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
        const glm::dvec3 h(st * std::cos(phi), st * std::sin(phi), ct);
        const double vh = glm::dot(v, h);
        const glm::dvec3 l = 2.0 * vh * h - v;
        const double nl = l.z, nh = h.z;
        if (nl <= 0 || vh <= 0) continue;
        // G_vis = G (v.h) / ((n.h)(n.v)) is the estimator of the BRDF times n.l over this pdf.
        double gvis;
        if (kind == BrdfLutKind::Ggx) {
            const double k = 0.5 * alpha;
            gvis = schlickG1(nv, k) * schlickG1(nl, k) * vh / (nh * nv);
        } else {
            gvis = smithCorrelatedV(nv, nl, a2) * 4.0 * nl * vh / nh;
        }
        const double fc = std::pow(1.0 - vh, 5.0);
        if (kind == BrdfLutKind::Ggx) {
            x += (1.0 - fc) * gvis;
            y += fc * gvis;
        } else {
            x += fc * gvis;
            y += gvis;
        }
    }
    return {x / samples, y / samples};
}

glm::dvec2 charlieValue(double nv, double alpha, int samples) {
    const glm::dvec3 v(std::sqrt(std::max(0.0, 1.0 - nv * nv)), 0.0, nv);
    double r = 0;
    for (int i = 0; i < samples; ++i) {
        // Uniform hemisphere sample of h (pdf 1/(2 pi)); dl = 4 (v.h) dh.
        const double u1 = (i + 0.5) / samples, u2 = radicalInverse(unsigned(i));
        const double phi = 2.0 * kPi * u1, ct = 1.0 - u2, st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
        const glm::dvec3 h(st * std::cos(phi), st * std::sin(phi), ct);
        const double vh = glm::dot(v, h);
        const glm::dvec3 l = 2.0 * vh * h - v;
        const double nl = l.z;
        if (nl <= 0 || vh <= 0) continue;
        const double vis = 1.0 / (4.0 * (nl + nv - nl * nv));
        r += vis * charlieD(alpha, h.z) * nl * 4.0 * vh * 2.0 * kPi;
    }
    return {r / samples, 0.0};
}

}  // namespace

std::string_view brdfLutKindName(BrdfLutKind kind) {
    switch (kind) {
        case BrdfLutKind::Ggx:
            return "ggx";
        case BrdfLutKind::GgxMultiscatter:
            return "ggx-multiscatter";
        default:
            return "charlie";
    }
}

std::optional<BrdfLutKind> parseBrdfLutKind(std::string_view name) {
    for (BrdfLutKind k : {BrdfLutKind::Ggx, BrdfLutKind::GgxMultiscatter, BrdfLutKind::Charlie})
        if (brdfLutKindName(k) == name) return k;
    return std::nullopt;
}

glm::dvec2 brdfLutValue(BrdfLutKind kind, double n_dot_v, double roughness, int samples) {
    const double alpha = roughness * roughness;
    if (kind == BrdfLutKind::Charlie) return charlieValue(n_dot_v, std::max(alpha, 1e-4), samples);
    return ggxValue(kind, n_dot_v, alpha, samples);
}

Result<BrdfLut> brdfLut(BrdfLutKind kind, int size, const ExecOptions& exec) {
    if (size < 1 || size > 4096)
        return makeError(ErrorCode::InvalidArgument, "LUT size " + std::to_string(size) + " is outside 1..4096");
    BrdfLut lut;
    lut.kind = kind;
    lut.size = size;
    lut.rg.assign(size_t(size) * size * 2, 0.0f);
    parallelFor(exec, size, [&](long long j) {
        for (int i = 0; i < size; ++i) {
            const glm::dvec2 v = brdfLutValue(kind, (i + 0.5) / size, (j + 0.5) / size);
            lut.rg[(size_t(j) * size + i) * 2] = float(v.x);
            lut.rg[(size_t(j) * size + i) * 2 + 1] = float(v.y);
        }
    });
    if (exec.progress) exec.progress(size, size);
    return lut;
}

}  // namespace probe
