// SPDX-License-Identifier: Apache-2.0
#include "report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <probe/envmap_layout.h>

namespace probe::diff_tool {

namespace {

using nlohmann::ordered_json;
constexpr const char* kChannels[4] = {"r", "g", "b", "luminance"};

ordered_json vec3(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

// JSON has no infinity: +inf (a NaN/Inf texel against a finite one) is written as the string "inf".
ordered_json num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(v > 0 ? "inf" : "nan"); }

std::string sci(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", v);
    return buf;
}

std::string dirText(const glm::dvec3& d) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.4f, %.4f, %.4f)", d.x, d.y, d.z);
    return buf;
}

}  // namespace

ordered_json shJson(const ShDiff& d) {
    ordered_json ch = ordered_json::object();
    for (int c = 0; c < 4; ++c) {
        const ShSphereDiff& s = d.channels[size_t(c)];
        ch[kChannels[c]] = {{"max_rel", num(s.max_rel)},
                            {"rms_rel", num(s.rms_rel)},
                            {"max_abs", s.max_abs},
                            {"rms_abs", s.rms_abs},
                            {"max_e", s.max_e},
                            {"worst_direction", vec3(s.worst_dir)},
                            {"e_a", s.e_a},
                            {"e_b", s.e_b}};
    }
    ordered_json bands = ordered_json::array();
    for (const ShBandDiff& b : d.bands)
        bands.push_back({{"l", b.l}, {"max_abs_radiance", vec3(b.max_abs_radiance)}, {"rms_rel", num(b.rms_rel)}});
    return {{"order", d.order},
            {"max_method", d.max_method},
            {"transform_differs", d.transform_differs},
            {"irradiance", ch},
            {"bands", bands}};
}

ordered_json envJson(const EnvDiff& d, double percentile) {
    ordered_json ch = ordered_json::object();
    for (int c = 0; c < 4; ++c) {
        const EnvChannelDiff& s = d.channels[size_t(c)];
        ch[kChannels[c]] = {{"mean_rel", num(s.mean_rel)},
                            {"rms_rel", num(s.rms_rel)},
                            {"max_rel", num(s.max_rel)},
                            {"percentile_rel", num(s.percentile_rel)},
                            {"max_abs", num(s.max_abs)},
                            {"worst_direction", vec3(s.worst_dir)},
                            {"worst_texel", {{"image", s.worst_image}, {"x", s.worst_x}, {"y", s.worst_y}}},
                            {"worst_a", num(s.worst_a)},
                            {"worst_b", num(s.worst_b)}};
    }
    ordered_json layout = {
        {"layout", layoutName(d.layout.layout)}, {"width", d.layout.width}, {"height", d.layout.height}};
    if (d.layout.layout == Layout::LatLong) layout["latlongConvention"] = conventionName(d.layout.convention);
    return {{"layout", layout}, {"texels", d.texels}, {"percentile", percentile}, {"channels", ch}};
}

ordered_json cubeJson(const CubeDiff& d, double percentile) {
    ordered_json levels = ordered_json::array();
    for (size_t k = 0; k < d.levels.size(); ++k) {
        ordered_json l = envJson(d.levels[k], percentile);
        l.erase("layout");
        l.erase("percentile");
        levels.push_back(ordered_json{{"level", k}, {"size", d.levels[k].layout.width}});
        levels.back().update(l);
    }
    return {{"percentile", percentile}, {"levels", levels}};
}

ordered_json shadowJson(const ShadowDiff& d) {
    ordered_json maps = ordered_json::array();
    for (const ShadowMapDiff& m : d.maps)
        maps.push_back({{"key", m.key},
                        {"file_a", m.file_a},
                        {"file_b", m.file_b},
                        {"width", m.width},
                        {"height", m.height},
                        {"tol_depth", m.tol_depth},
                        {"texels", m.texels},
                        {"agree", m.agree},
                        {"agree_share", m.agree_share},
                        {"depth_mismatch", m.depth_mismatch},
                        {"covered_a_only", m.covered_a_only},
                        {"covered_b_only", m.covered_b_only},
                        {"max_depth_diff", m.max_depth_diff},
                        {"mean_depth_diff", m.mean_depth_diff},
                        {"worst_texel", {{"x", m.worst_x}, {"y", m.worst_y}}},
                        {"matrix_max_diff", m.matrix_max_diff},
                        {"matrix_max_rel", num(m.matrix_max_rel)},
                        {"matrix_worst", m.matrix_worst},
                        {"near_diff", m.near_diff},
                        {"far_diff", m.far_diff}});
    ordered_json planar = ordered_json::object();
    for (const auto& [light, rel] : d.planar_max_diff) planar[light] = num(rel);
    return {{"only_in_a", d.only_in_a}, {"only_in_b", d.only_in_b}, {"maps", maps}, {"planar_max_rel", planar}};
}

std::string shSummary(const ShDiff& d) {
    int worst = 0;
    for (int c = 1; c < 4; ++c)
        if (d.channels[size_t(c)].max_rel > d.channels[size_t(worst)].max_rel) worst = c;
    const ShSphereDiff& y = d.channels[3];
    const ShSphereDiff& w = d.channels[size_t(worst)];
    std::string s = "sh order " + std::to_string(d.order) + ": max |dE|/max E " + sci(w.max_rel) + " (" +
                    kChannels[worst] + ", at " + dirText(w.worst_dir) + "), luminance max " + sci(y.max_rel) + " rms " +
                    sci(y.rms_rel);
    if (d.transform_differs) s += ", convention.transform differs";
    return s;
}

std::string envSummary(const EnvDiff& d, double percentile) {
    int worst = 0;
    for (int c = 1; c < 4; ++c)
        if (d.channels[size_t(c)].max_rel > d.channels[size_t(worst)].max_rel) worst = c;
    const EnvChannelDiff& w = d.channels[size_t(worst)];
    const EnvChannelDiff& y = d.channels[3];
    char pct[32];
    std::snprintf(pct, sizeof pct, "p%g", percentile * 100.0);
    return std::string("environment ") + std::string(layoutName(d.layout.layout)) + " " +
           std::to_string(d.layout.width) + "x" + std::to_string(d.layout.height) + ": max rel " + sci(w.max_rel) +
           " (" + kChannels[worst] + ", at " + dirText(w.worst_dir) + "), luminance mean " + sci(y.mean_rel) + " rms " +
           sci(y.rms_rel) + " " + pct + " " + sci(y.percentile_rel);
}

std::string cubeSummary(const CubeDiff& d, double percentile) {
    size_t worst = 0;
    auto level_max = [&](size_t k) {
        double m = 0.0;
        for (const EnvChannelDiff& c : d.levels[k].channels) m = std::max(m, c.max_rel);
        return m;
    };
    for (size_t k = 1; k < d.levels.size(); ++k)
        if (level_max(k) > level_max(worst)) worst = k;
    std::string s = "cube " + std::to_string(d.levels.size()) + " level(s) of " +
                    std::to_string(d.levels.empty() ? 0 : d.levels[0].layout.width) + "^2";
    if (d.levels.empty()) return s;
    const std::string level = envSummary(d.levels[worst], percentile);
    return s + ", worst level " + std::to_string(worst) + level.substr(level.find(':'));
}

std::string shadowSummary(const ShadowDiff& d) {
    long long texels = 0, agree = 0, coverage = 0;
    double depth = 0.0, matrix = 0.0;
    for (const ShadowMapDiff& m : d.maps) {
        texels += m.texels;
        agree += m.agree;
        coverage += m.covered_a_only + m.covered_b_only;
        depth = std::max(depth, m.max_depth_diff);
        matrix = std::max(matrix, m.matrix_max_diff);
    }
    std::string s = "shadow " + std::to_string(d.maps.size()) + " map(s)";
    if (!d.only_in_a.empty() || !d.only_in_b.empty())
        s += " (+" + std::to_string(d.only_in_a.size()) + " only in A, " + std::to_string(d.only_in_b.size()) +
             " only in B)";
    s += ": " + std::to_string(texels - agree) + " of " + std::to_string(texels) + " texels disagree (" +
         std::to_string(coverage) + " coverage), max depth diff " + sci(depth) + ", max matrix element diff " +
         sci(matrix);
    return s;
}

std::string mismatchText(const std::vector<ConventionMismatch>& m) {
    std::string s;
    for (size_t i = 0; i < m.size() && i < 3; ++i) {
        if (i) s += "; ";
        s += m[i].field + " '" + m[i].a + "' (A) vs '" + m[i].b + "' (B)";
    }
    if (m.size() > 3) s += "; and " + std::to_string(m.size() - 3) + " more";
    return s;
}

}  // namespace probe::diff_tool
