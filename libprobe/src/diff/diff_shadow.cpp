// SPDX-License-Identifier: Apache-2.0
// Shadow-map set comparison (docs/probediff.md#shadow-maps): maps matched by light and
// face/cascade, their matrices element by element, and every texel's depth.
#include <probe/diff.h>

#include <probe/scene.h>

#include <cmath>
#include <map>

namespace probe {

namespace {

struct MatrixDiff {
    double max_diff = 0.0, max_rel = 0.0;
    std::string worst;
};

void compareMatrix(const char* name, const glm::dmat4& a, const glm::dmat4& b, MatrixDiff& d) {
    double scale = 0.0;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) scale = std::max(scale, std::abs(b[c][r]));
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) {
            const double diff = std::abs(a[c][r] - b[c][r]);
            const double rel = diff == 0.0 ? 0.0 : (scale > 0.0 ? diff / scale : INFINITY);
            if (rel > d.max_rel || (rel == d.max_rel && diff > d.max_diff)) {
                d.max_rel = rel;
                d.max_diff = diff;
                d.worst = std::string(name) + "[" + std::to_string(c) + "][" + std::to_string(r) + "]";
            }
        }
}

// Texel-by-texel depth agreement; `d` has the sizes and tolerance set.
void compareDepths(const std::vector<float>& za, const std::vector<float>& zb, ShadowMapDiff& d) {
    double sum = 0.0;
    long long both = 0;
    for (size_t k = 0; k < za.size(); ++k) {
        const bool fa = std::isfinite(za[k]), fb = std::isfinite(zb[k]);
        if (fa && fb) {
            const double diff = std::abs(double(za[k]) - double(zb[k]));
            ++both;
            sum += diff;
            if (diff > d.max_depth_diff) {
                d.max_depth_diff = diff;
                d.worst_x = int(k % size_t(d.width));
                d.worst_y = int(k / size_t(d.width));
            }
            if (diff <= d.tol_depth)
                ++d.agree;
            else
                ++d.depth_mismatch;
        } else if (fa) {
            ++d.covered_a_only;
        } else if (fb) {
            ++d.covered_b_only;
        } else {
            ++d.agree;  // empty in both
        }
    }
    d.mean_depth_diff = both > 0 ? sum / double(both) : 0.0;
    d.agree_share = d.texels > 0 ? double(d.agree) / double(d.texels) : 1.0;
}

}  // namespace

std::string shadowMapKey(const ShadowSidecarLight& light, const ShadowSidecarMap& map) {
    std::string k = light.name;
    if (light.node) k += "/n" + std::to_string(*light.node);
    if (map.face >= 0) k += "/f" + std::to_string(map.face);
    if (map.cascade >= 0) k += "/c" + std::to_string(map.cascade);
    return k;
}

Result<ShadowDiff> diffShadows(const ShadowSidecar& a, const ShadowSidecar& b, const ShadowDiffOptions& opt) {
    if (opt.tol_depth && !(*opt.tol_depth >= 0.0))
        return makeError(ErrorCode::InvalidArgument, "tol_depth must be >= 0");
    using Entry = std::pair<const ShadowSidecarLight*, const ShadowSidecarMap*>;
    auto index = [](const ShadowSidecar& s, std::vector<std::string>& order) {
        std::map<std::string, Entry> m;
        for (const ShadowSidecarLight& l : s.lights)
            for (const ShadowSidecarMap& mp : l.maps) {
                const std::string k = shadowMapKey(l, mp);
                if (m.emplace(k, Entry{&l, &mp}).second) order.push_back(k);
            }
        return m;
    };
    std::vector<std::string> order_a, order_b;
    const auto ia = index(a, order_a), ib = index(b, order_b);
    for (const ShadowSidecar* s : {&a, &b})
        for (const ShadowSidecarLight& l : s->lights)
            for (const ShadowSidecarMap& m : l.maps)
                if (m.z.size() != size_t(m.width) * size_t(m.height))
                    return makeError(ErrorCode::InvalidArgument,
                                     "depth image of " + shadowMapKey(l, m) + " does not match its size");
    ShadowDiff out;
    for (const std::string& k : order_a)
        if (!ib.count(k)) out.only_in_a.push_back(k);
    for (const std::string& k : order_b)
        if (!ia.count(k)) out.only_in_b.push_back(k);
    for (const std::string& k : order_a) {
        auto it = ib.find(k);
        if (it == ib.end()) continue;
        const auto [la, ma] = ia.at(k);
        const auto [lb, mb] = it->second;
        if (la->type != lb->type)
            out.mismatches.push_back({k + ": type", lightKindName(la->type), lightKindName(lb->type)});
        if (ma->width != mb->width || ma->height != mb->height)
            out.mismatches.push_back({k + ": size", std::to_string(ma->width) + "x" + std::to_string(ma->height),
                                      std::to_string(mb->width) + "x" + std::to_string(mb->height)});
        if (ma->radial != mb->radial)
            out.mismatches.push_back(
                {k + ": depth", ma->radial ? "radial" : "view-z", mb->radial ? "radial" : "view-z"});
        if (la->type != lb->type || ma->width != mb->width || ma->height != mb->height || ma->radial != mb->radial)
            continue;
        ShadowMapDiff d;
        d.key = k;
        d.file_a = ma->file;
        d.file_b = mb->file;
        d.width = ma->width;
        d.height = ma->height;
        d.texels = (long long)ma->width * ma->height;
        d.tol_depth = opt.tol_depth ? *opt.tol_depth : mb->bias_constant;
        compareDepths(ma->z, mb->z, d);
        MatrixDiff md;
        compareMatrix("view", ma->view, mb->view, md);
        compareMatrix("projection", ma->projection, mb->projection, md);
        compareMatrix("viewProjection", ma->view_projection, mb->view_projection, md);
        if (ma->shadow_matrix && mb->shadow_matrix)
            compareMatrix("shadowMatrix", *ma->shadow_matrix, *mb->shadow_matrix, md);
        d.matrix_max_diff = md.max_diff;
        d.matrix_max_rel = md.max_rel;
        d.matrix_worst = md.worst;
        d.near_diff = std::abs(ma->near_plane - mb->near_plane);
        d.far_diff = std::abs(ma->far_plane - mb->far_plane);
        out.maps.push_back(std::move(d));
    }
    // planar projection-shadow matrices, per light present in both
    for (const ShadowSidecarLight& la : a.lights)
        for (const ShadowSidecarLight& lb : b.lights)
            if (la.name == lb.name && la.node == lb.node && la.planar && lb.planar) {
                MatrixDiff md;
                compareMatrix("planar", *la.planar, *lb.planar, md);
                out.planar_max_diff.emplace_back(la.name + (la.node ? "/n" + std::to_string(*la.node) : ""),
                                                 md.max_rel);
            }
    return out;
}

}  // namespace probe
