// SPDX-License-Identifier: Apache-2.0
// BVH construction (median split) and ray traversal; see bvh.h.
#include <probe/bvh.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace probe {
namespace {

constexpr std::uint32_t kLeafSize = 4;

bool rayBox(const glm::dvec3& lo, const glm::dvec3& hi, const glm::dvec3& o, const glm::dvec3& inv_d, double t0,
            double t1) {
    for (int a = 0; a < 3; ++a) {
        double ta = (lo[a] - o[a]) * inv_d[a], tb = (hi[a] - o[a]) * inv_d[a];
        if (ta > tb) std::swap(ta, tb);
        if (std::isnan(ta) || std::isnan(tb)) continue;  // origin on a slab plane with zero direction
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return false;
    }
    return true;
}

}  // namespace

Bvh buildBvh(const Scene& scene) {
    Bvh bvh;
    const std::size_t n = scene.triangles.size();
    bvh.order.resize(n);
    std::vector<glm::dvec3> centroid(n);
    for (std::size_t i = 0; i < n; ++i) {
        bvh.order[i] = std::uint32_t(i);
        const auto& t = scene.triangles[i];
        centroid[i] = (t.p[0] + t.p[1] + t.p[2]) / 3.0;
    }
    struct Task {
        std::uint32_t node, begin, end;
    };
    bvh.nodes.reserve(2 * n / kLeafSize + 2);
    bvh.nodes.push_back({});
    std::vector<Task> stack{{0, 0, std::uint32_t(n)}};
    while (!stack.empty()) {
        Task task = stack.back();
        stack.pop_back();
        glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
        glm::dvec3 clo = lo, chi = hi;
        for (std::uint32_t k = task.begin; k < task.end; ++k) {
            const auto& t = scene.triangles[bvh.order[k]];
            for (const auto& p : t.p) {
                lo = glm::min(lo, p);
                hi = glm::max(hi, p);
            }
            clo = glm::min(clo, centroid[bvh.order[k]]);
            chi = glm::max(chi, centroid[bvh.order[k]]);
        }
        bvh.nodes[task.node].lo = lo;
        bvh.nodes[task.node].hi = hi;
        const std::uint32_t count = task.end - task.begin;
        glm::dvec3 ext = chi - clo;
        int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
        if (count <= kLeafSize || ext[axis] <= 0.0) {
            bvh.nodes[task.node].first = task.begin;
            bvh.nodes[task.node].count = count;
            continue;
        }
        std::uint32_t mid = task.begin + count / 2;
        std::nth_element(bvh.order.begin() + task.begin, bvh.order.begin() + mid, bvh.order.begin() + task.end,
                         [&](std::uint32_t a, std::uint32_t b) {
                             if (centroid[a][axis] != centroid[b][axis]) return centroid[a][axis] < centroid[b][axis];
                             return a < b;
                         });
        // both children are allocated together: right = left + 1
        std::uint32_t left = std::uint32_t(bvh.nodes.size());
        bvh.nodes.push_back({});
        std::uint32_t right = std::uint32_t(bvh.nodes.size());
        bvh.nodes.push_back({});
        bvh.nodes[task.node].first = left;
        bvh.nodes[task.node].count = 0;
        stack.push_back({right, mid, task.end});
        stack.push_back({left, task.begin, mid});
    }
    return bvh;
}

namespace {

template <class Visit>
void traverse(const Bvh& bvh, const glm::dvec3& o, const glm::dvec3& d, double t_min, double& t_max, Visit&& visit) {
    if (bvh.nodes.empty()) return;
    glm::dvec3 inv_d(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
    std::uint32_t stack[128];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const Bvh::Node& node = bvh.nodes[stack[--sp]];
        if (!rayBox(node.lo, node.hi, o, inv_d, t_min, t_max)) continue;
        if (node.count > 0) {
            for (std::uint32_t k = node.first; k < node.first + node.count; ++k)
                if (visit(bvh.order[k])) return;
        } else if (sp + 2 <= 128) {
            stack[sp++] = node.first + 1;
            stack[sp++] = node.first;
        }
    }
}

// Möller–Trumbore, closed on the edges; returns t or NaN.
bool hitTriangle(const SceneTriangle& tri, const glm::dvec3& o, const glm::dvec3& d, double& t, double& u, double& v,
                 double& det) {
    glm::dvec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
    glm::dvec3 pv = glm::cross(d, e2);
    det = glm::dot(e1, pv);
    if (det == 0.0) return false;
    double inv = 1.0 / det;
    glm::dvec3 tv = o - tri.p[0];
    u = glm::dot(tv, pv) * inv;
    if (u < 0.0 || u > 1.0) return false;
    glm::dvec3 qv = glm::cross(tv, e1);
    v = glm::dot(d, qv) * inv;
    if (v < 0.0 || u + v > 1.0) return false;
    t = glm::dot(e2, qv) * inv;
    return true;
}

}  // namespace

std::optional<RayHit> intersectRay(const Bvh& bvh, const Scene& scene, const glm::dvec3& origin,
                                   const glm::dvec3& direction, double t_min, double t_max, CullMode cull) {
    std::optional<RayHit> best;
    double limit = t_max;
    traverse(bvh, origin, direction, t_min, limit, [&](std::uint32_t ti) {
        const SceneTriangle& tri = scene.triangles[ti];
        double t, u, v, det;
        if (!hitTriangle(tri, origin, direction, t, u, v, det)) return false;
        if (!(t > t_min && t < limit)) return false;
        if (cull != CullMode::None && !scene.materials[tri.material].double_sided) {
            // Möller–Trumbore's det = e1 · (d × e2) = −d · (e1 × e2): positive when the face's
            // counter-clockwise normal points against the ray, i.e. the face is front-facing.
            const bool front = det > 0.0;
            if (cull == CullMode::Back && !front) return false;
            if (cull == CullMode::Front && front) return false;
        }
        if (!alphaCovers(scene, ti, 1.0 - u - v, u, v)) return false;
        best = RayHit{t, ti, u, v};
        limit = t;
        return false;
    });
    return best;
}

bool occluded(const Bvh& bvh, const Scene& scene, const glm::dvec3& origin, const glm::dvec3& direction, double t_min,
              double t_max) {
    bool hit = false;
    double limit = t_max;
    traverse(bvh, origin, direction, t_min, limit, [&](std::uint32_t ti) {
        double t, u, v, det;
        if (!hitTriangle(scene.triangles[ti], origin, direction, t, u, v, det)) return false;
        if (!(t > t_min && t < t_max)) return false;
        if (!alphaCovers(scene, ti, 1.0 - u - v, u, v)) return false;
        hit = true;
        return true;
    });
    return hit;
}

}  // namespace probe
