// SPDX-License-Identifier: Apache-2.0
// A bounding-volume hierarchy over a Scene's world-space triangles and exact ray queries on it:
// the independent visibility oracle of the shadow-map tests and the ray-cast fallback of
// probeview. Double precision throughout; the triangle test is Möller & Trumbore (1997),
// closed on the edges; alphaMode MASK is honoured through alphaCovers().
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include <probe/scene.h>
#include <probe/shadow_raster.h>

namespace probe {

/// Axis-aligned BVH (median split on the longest centroid axis, up to 4 triangles a leaf).
struct Bvh {
    struct Node {
        glm::dvec3 lo, hi;
        std::uint32_t first = 0;  ///< leaf: first index into `order`; inner: the left child (right = first + 1)
        std::uint32_t count = 0;  ///< triangles in a leaf, 0 for inner nodes
    };
    std::vector<Node> nodes;
    std::vector<std::uint32_t> order;  ///< triangle indices, leaves reference ranges of it
};

/// Builds the BVH of every triangle of `scene`. Deterministic. The scene must outlive queries.
Bvh buildBvh(const Scene& scene);

/// The closest hit along a ray.
struct RayHit {
    double t = 0.0;  ///< distance along the (unit) direction
    std::uint32_t triangle = 0;
    double b1 = 0.0, b2 = 0.0;  ///< barycentric coordinates of p[1] and p[2]
};

/// Closest intersection with t ∈ (t_min, t_max). `cull` discards faces as the rasteriser
/// does: a face is front-facing when (p1 − p0)×(p2 − p0) points against the ray.
/// doubleSided materials are never culled; alpha-masked points that do not cover are skipped.
std::optional<RayHit> intersectRay(const Bvh& bvh, const Scene& scene, const glm::dvec3& origin,
                                   const glm::dvec3& direction, double t_min, double t_max,
                                   CullMode cull = CullMode::None);

/// Whether anything covers the open segment (t_min, t_max) of the ray (any hit, no culling).
bool occluded(const Bvh& bvh, const Scene& scene, const glm::dvec3& origin, const glm::dvec3& direction, double t_min,
              double t_max);

}  // namespace probe
