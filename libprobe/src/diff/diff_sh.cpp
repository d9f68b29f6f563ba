// SPDX-License-Identifier: Apache-2.0
// SH comparison (docs/probediff.md#sh): the irradiance difference dE(n) = sum A_l dL_lm Y_lm(n)
// over the whole sphere. RMS by Parseval (the basis is orthonormal: (1/4pi) int dE^2 =
// sum (A_l dL_lm)^2 / 4pi). Maxima: for order <= 2 dE is the quadric n^T M n of Ramamoorthi &
// Hanrahan 2001, maximised exactly on the sphere (quadricMinimumOnSphere, a trust-region
// secular equation); above, the best of an icosphere refined by a local pattern search.
#include <probe/diff.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <probe/sh.h>

namespace probe {

namespace {

constexpr double kFourPi = 4.0 * std::numbers::pi;

double evalCoeffs(const std::vector<double>& c, int order, const glm::dvec3& d) {
    double y[shCoeffCount(kMaxShOrder)];
    shBasis(order, d, y);
    double s = 0.0;
    for (int i = 0; i < shCoeffCount(order); ++i) s += c[size_t(i)] * y[i];
    return s;
}

// Order <= 2: f = n^T M n with M the Ramamoorthi-Hanrahan matrix of the "radiance" c_lm / A_l
// (irradianceMatrices() multiplies band l by A_l again), maximised as -min(-f).
SphereExtremum quadricMax(const std::vector<double>& c, int order) {
    ShCoeffs r = ShCoeffs::zero(2);
    for (int l = 0; l <= order; ++l)
        for (int m = -l; m <= l; ++m) r.rgb[size_t(shIndex(l, m))].x = c[size_t(shIndex(l, m))] / irradianceFactor(l);
    const glm::dmat4 neg = -irradianceMatrices(r).m[0];
    SphereExtremum e = quadricMinimumOnSphere(neg);
    e.value = evalCoeffs(c, order, e.dir);
    return e;
}

// Local pattern search on the sphere from `p`: eight tangent directions, step halved when none
// improves, down to 1e-10 rad (f is smooth, so the value is then exact to rounding).
SphereExtremum refine(const std::vector<double>& c, int order, glm::dvec3 p) {
    double fp = evalCoeffs(c, order, p);
    for (double step = 0.02; step > 1e-10;) {
        const glm::dvec3 helper = std::abs(p.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        const glm::dvec3 t1 = glm::normalize(glm::cross(p, helper)), t2 = glm::cross(p, t1);
        bool moved = false;
        for (int k = 0; k < 8 && !moved; ++k) {
            const double a = k * std::numbers::pi / 4.0;
            const glm::dvec3 q = glm::normalize(p + step * (std::cos(a) * t1 + std::sin(a) * t2));
            const double fq = evalCoeffs(c, order, q);
            if (fq > fp) {
                p = q;
                fp = fq;
                moved = true;
            }
        }
        if (!moved) step *= 0.5;
    }
    return SphereExtremum{fp, p};
}

// Order > 2: icosphere vertices by decreasing f; up to 32 seeds at least 8 degrees apart (so
// that every separate peak gets one), each refined; the best wins.
SphereExtremum icosphereMax(const std::vector<double>& c, int order) {
    const std::vector<glm::dvec3>& v = icosphereDirections();
    std::vector<std::pair<double, size_t>> f(v.size());
    for (size_t i = 0; i < v.size(); ++i) f[i] = {evalCoeffs(c, order, v[i]), i};
    std::sort(f.begin(), f.end(), [](const auto& x, const auto& y) {
        return x.first > y.first || (x.first == y.first && x.second < y.second);
    });
    const double min_cos = std::cos(8.0 * std::numbers::pi / 180.0);
    std::vector<glm::dvec3> seeds;
    for (size_t i = 0; i < f.size() && seeds.size() < 32; ++i) {
        const glm::dvec3& d = v[f[i].second];
        if (std::none_of(seeds.begin(), seeds.end(), [&](const glm::dvec3& s) { return glm::dot(s, d) > min_cos; }))
            seeds.push_back(d);
    }
    SphereExtremum best{-std::numeric_limits<double>::infinity(), seeds.front()};
    for (const glm::dvec3& s : seeds) {
        const SphereExtremum e = refine(c, order, s);
        if (e.value > best.value) best = e;
    }
    return best;
}

// Irradiance coefficients A_l * c_lm of one channel (0..2) or of luminance (weights w).
std::vector<double> irradianceOf(const ShCoeffs& radiance, int channel, const glm::dvec3& w) {
    std::vector<double> e(radiance.rgb.size());
    for (int l = 0; l <= radiance.order; ++l)
        for (int m = -l; m <= l; ++m) {
            const glm::dvec3& v = radiance.rgb[size_t(shIndex(l, m))];
            e[size_t(shIndex(l, m))] = irradianceFactor(l) * (channel < 3 ? v[channel] : glm::dot(v, w));
        }
    return e;
}

ShSphereDiff sphereDiff(const std::vector<double>& ea, const std::vector<double>& eb, int order) {
    std::vector<double> d(ea.size()), neg(ea.size());
    double sum_sq = 0.0;
    for (size_t i = 0; i < ea.size(); ++i) {
        d[i] = ea[i] - eb[i];
        neg[i] = -d[i];
        sum_sq += d[i] * d[i];
    }
    ShSphereDiff s;
    const SphereExtremum hi = shMaxOnSphere(d, order), lo = shMaxOnSphere(neg, order);
    s.worst_dir = hi.value >= lo.value ? hi.dir : lo.dir;
    s.max_abs = std::abs(evalCoeffs(d, order, s.worst_dir));
    if (sum_sq == 0.0) s.max_abs = 0.0;  // all coefficients equal: exactly 0 everywhere
    s.rms_abs = std::sqrt(sum_sq / kFourPi);
    s.max_e = shMaxOnSphere(eb, order).value;
    s.e_a = evalCoeffs(ea, order, s.worst_dir);
    s.e_b = evalCoeffs(eb, order, s.worst_dir);
    const double inf = std::numeric_limits<double>::infinity();
    s.max_rel = s.max_e > 0.0 ? s.max_abs / s.max_e : (s.max_abs == 0.0 ? 0.0 : inf);
    s.rms_rel = s.max_e > 0.0 ? s.rms_abs / s.max_e : (s.rms_abs == 0.0 ? 0.0 : inf);
    return s;
}

std::string numberText(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::vector<ConventionMismatch> conventionMismatches(const ShDocument& a, const ShDocument& b) {
    std::vector<ConventionMismatch> out;
    if (a.radiance->order != b.radiance->order)
        out.push_back({"convention.order", std::to_string(a.radiance->order), std::to_string(b.radiance->order)});
    const std::string wa(windowName(a.convention.window)), wb(windowName(b.convention.window));
    const std::pair<const char*, std::pair<const std::string*, const std::string*>> fields[] = {
        {"convention.frame", {&a.convention.frame, &b.convention.frame}},
        {"convention.basis", {&a.convention.basis, &b.convention.basis}},
        {"convention.index", {&a.convention.index, &b.convention.index}},
        {"convention.window", {&wa, &wb}},
        {"convention.workingSpace", {&a.convention.working_space, &b.convention.working_space}}};
    for (const auto& [name, v] : fields)
        if (*v.first != *v.second) out.push_back({name, *v.first, *v.second});
    const std::optional<double>&ca = a.convention.cutoff, &cb = b.convention.cutoff;
    if (ca != cb) out.push_back({"convention.cutoff", ca ? numberText(*ca) : "null", cb ? numberText(*cb) : "null"});
    return out;
}

}  // namespace

std::optional<glm::dvec3> luminanceWeights(std::string_view working_space) {
    if (working_space == "lin_rec709") return glm::dvec3(0.2126, 0.7152, 0.0722);
    if (working_space == "ACEScg") return glm::dvec3(0.2722287168, 0.6740817658, 0.0536895174);
    return std::nullopt;
}

SphereExtremum shMaxOnSphere(const std::vector<double>& c, int order) {
    PROBE_ASSERT(order >= 0 && order <= kMaxShOrder && c.size() == size_t(shCoeffCount(order)),
                 "shMaxOnSphere: bad order");
    return order <= 2 ? quadricMax(c, order) : icosphereMax(c, order);
}

Result<ShDiff> diffSh(const ShDocument& a, const ShDocument& b) {
    for (const ShDocument* s : {&a, &b}) {
        if (!s->radiance) return makeError(ErrorCode::InvalidArgument, "diffSh: the document has no radiance");
        if (s->radiance->order < 0 || s->radiance->order > kMaxShOrder ||
            s->radiance->rgb.size() != size_t(shCoeffCount(s->radiance->order)))
            return makeError(ErrorCode::InvalidArgument, "diffSh: coefficient count does not match the order");
    }
    ShDiff out;
    out.mismatches = conventionMismatches(a, b);
    if (!out.mismatches.empty()) return out;
    const int order = a.radiance->order;
    out.order = order;
    out.max_method = order <= 2 ? "exact" : "icosphere+refine";
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            out.transform_differs |= a.convention.transform[c][r] != b.convention.transform[c][r];
    const glm::dvec3 w = luminanceWeights(a.convention.working_space).value_or(glm::dvec3(0.2126, 0.7152, 0.0722));
    for (int ch = 0; ch < 4; ++ch)
        out.channels[size_t(ch)] =
            sphereDiff(irradianceOf(*a.radiance, ch, w), irradianceOf(*b.radiance, ch, w), order);
    const double max_e_y = out.channels[3].max_e;
    for (int l = 0; l <= order; ++l) {
        ShBandDiff band;
        band.l = l;
        double sum_sq = 0.0;
        for (int m = -l; m <= l; ++m) {
            const glm::dvec3 d = a.radiance->rgb[size_t(shIndex(l, m))] - b.radiance->rgb[size_t(shIndex(l, m))];
            band.max_abs_radiance = glm::max(band.max_abs_radiance, glm::abs(d));
            const double e = irradianceFactor(l) * glm::dot(d, w);
            sum_sq += e * e;
        }
        const double rms = std::sqrt(sum_sq / kFourPi);
        band.rms_rel = max_e_y > 0.0 ? rms / max_e_y : (rms == 0.0 ? 0.0 : std::numeric_limits<double>::infinity());
        out.bands.push_back(band);
    }
    return out;
}

}  // namespace probe
