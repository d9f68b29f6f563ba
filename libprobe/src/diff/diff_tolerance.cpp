// SPDX-License-Identifier: Apache-2.0
// Which metric of a comparison report exceeds its tolerance (docs/probediff.md#tolerances).
#include <probe/diff.h>

#include <cstdio>

namespace probe {

namespace {

constexpr const char* kChannelNames[4] = {"R", "G", "B", "luminance"};

std::string sci(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", v);
    return buf;
}

}  // namespace

std::string shExcess(const ShDiff& d, const DiffTolerances& tol) {
    if (!d.mismatches.empty()) return "conventions differ (" + d.mismatches.front().field + ")";
    for (int c = 0; c < 4; ++c)
        if (!(d.channels[size_t(c)].max_rel <= tol.e))
            return std::string(kChannelNames[c]) + " max |dE|/max E " + sci(d.channels[size_t(c)].max_rel) +
                   " > tol-e " + sci(tol.e);
    return {};
}

std::string envExcess(const EnvDiff& d, const DiffTolerances& tol) {
    for (int c = 0; c < 4; ++c)
        if (!(d.channels[size_t(c)].max_rel <= tol.e))
            return std::string(kChannelNames[c]) + " max rel " + sci(d.channels[size_t(c)].max_rel) + " > tol-e " +
                   sci(tol.e);
    return {};
}

std::string cubeExcess(const CubeDiff& d, const DiffTolerances& tol) {
    if (!d.mismatches.empty()) return "chains not comparable (" + d.mismatches.front().field + ")";
    for (size_t k = 0; k < d.levels.size(); ++k)
        if (std::string e = envExcess(d.levels[k], tol); !e.empty()) return "level " + std::to_string(k) + ": " + e;
    return {};
}

std::string shadowExcess(const ShadowDiff& d, const DiffTolerances& tol) {
    if (!d.mismatches.empty()) return "maps not comparable (" + d.mismatches.front().field + ")";
    if (!d.only_in_a.empty())
        return std::to_string(d.only_in_a.size()) + " map(s) only in A (" + d.only_in_a.front() + ")";
    if (!d.only_in_b.empty())
        return std::to_string(d.only_in_b.size()) + " map(s) only in B (" + d.only_in_b.front() + ")";
    for (const ShadowMapDiff& m : d.maps) {
        if (!(m.agree_share >= tol.min_agree))
            return m.key + ": " + std::to_string(m.texels - m.agree) + " of " + std::to_string(m.texels) +
                   " texels disagree (agree " + sci(m.agree_share) + " < min-agree " + sci(tol.min_agree) + ")";
        if (!(m.matrix_max_rel <= tol.matrix))
            return m.key + ": " + m.matrix_worst + " differs by " + sci(m.matrix_max_diff) + " (relative " +
                   sci(m.matrix_max_rel) + " > tol " + sci(tol.matrix) + ")";
    }
    for (const auto& [light, rel] : d.planar_max_diff)
        if (!(rel <= tol.matrix))
            return light + ": planar matrix differs (relative " + sci(rel) + " > tol " + sci(tol.matrix) + ")";
    return {};
}

}  // namespace probe
