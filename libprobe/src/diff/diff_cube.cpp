// SPDX-License-Identifier: Apache-2.0
// Cube mip chain comparison (docs/probediff.md#prefiltered-cubes): the chains must match level
// for level in size and roughness; each level is then compared as a GL cube by diffEnvironment.
#include <probe/diff.h>

#include <cmath>
#include <cstdio>

namespace probe {

namespace {

std::string roughnessText(double r) {
    if (std::isnan(r)) return "(not stated)";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", r);
    return buf;
}

}  // namespace

Result<CubeDiff> diffCubeChains(const std::vector<CubeChainLevel>& a, const std::vector<CubeChainLevel>& b,
                                const EnvDiffOptions& opt) {
    for (const auto* chain : {&a, &b})
        for (const CubeChainLevel& l : *chain)
            if (l.size < 1 || l.rgb == nullptr)
                return makeError(ErrorCode::InvalidArgument, "a cube level without data");
    CubeDiff out;
    if (a.size() != b.size()) {
        out.mismatches.push_back({"levels", std::to_string(a.size()), std::to_string(b.size())});
        return out;
    }
    for (size_t k = 0; k < a.size(); ++k) {
        const std::string field = "level " + std::to_string(k);
        if (a[k].size != b[k].size)
            out.mismatches.push_back({field + " size", std::to_string(a[k].size), std::to_string(b[k].size)});
        // a level prefiltered for another roughness is another lighting (a file that does not
        // state it, such as a KTX2 of another tool, is taken as the other's)
        if (!std::isnan(a[k].roughness) && !std::isnan(b[k].roughness) &&
            std::abs(a[k].roughness - b[k].roughness) > 1e-6)
            out.mismatches.push_back(
                {field + " roughness", roughnessText(a[k].roughness), roughnessText(b[k].roughness)});
    }
    if (!out.mismatches.empty()) return out;
    for (size_t k = 0; k < a.size(); ++k) {
        const EnvLayout layout{Layout::Faces, LatLongConvention::Gltf, a[k].size, a[k].size};
        Result<EnvDiff> d = diffEnvironment(layout, a[k].rgb, b[k].rgb, opt);
        if (!d) return d.error();
        out.levels.push_back(std::move(*d));
    }
    return out;
}

}  // namespace probe
