// SPDX-License-Identifier: Apache-2.0
// The CPU depth rasteriser behind shadowbake (docs/shadowbake.md).
//
// Conventions:
//   - `view` is a right-handed OpenGL view matrix (camera looks down −Z), `projection` an
//     OpenGL projection (clip z ∈ [−w, w]; glm::ortho / glm::perspective).
//   - Image space is the EXR's: texel (i, j), column i left→right, row j top→bottom, texel
//     centres at (i + 0.5, j + 0.5). NDC x = 2(i + 0.5)/W − 1 and
//     NDC y = rowZeroNdcY · (1 − 2(j + 0.5)/H): rowZeroNdcY = +1 puts NDC y = +1 in row 0 (the
//     usual image orientation), −1 is the GL cube-face orientation.
//   - Coverage: a texel centre is covered when it lies inside the projected triangle, or on an
//     edge that is a top or a left edge in image space (D3D/GL top-left rule with y pointing
//     down). Edge functions are evaluated in double from canonically ordered endpoints, so
//     triangles sharing an edge cover every centre on it exactly once. No sub-pixel snapping.
//   - Depth: the exact plane value at the texel centre, in double, stored as float32:
//     orthographic → −z_view (affine); perspective → −z_view (perspective-correct: 1/w is
//     interpolated); Radial → |p − eye| = −z_view · |(x_ndc·tan½fovx, y_ndc·tan½fovy, 1)|.
//     Empty texels are +inf. Triangles are clipped against the near plane only (−w ≤ z); far
//     geometry is kept (the fitted far plane encloses the scene).
//   - Facing: front = counter-clockwise in NDC (x right, y up), as glFrontFace(GL_CCW);
//     SceneTriangle winding already accounts for mirrored node transforms. doubleSided
//     materials are never culled. alphaMode MASK is tested per texel (alphaCovers()).
//   - Output is the minimum over all covering triangles, so it does not depend on the order
//     of work: identical bytes for any thread count.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include <probe/error.h>
#include <probe/scene.h>
#include <probe/parallel.h>

namespace probe {

/// Which faces are discarded.
enum class CullMode { None, Back, Front };

/// What a depth texel stores.
enum class DepthKind {
    ViewZ,   ///< −z_view (directional, cascade and spot maps)
    Radial,  ///< |p − eye| (point-light cube faces)
};

/// One light view to rasterise.
struct RasterView {
    glm::dmat4 view{1.0};
    glm::dmat4 projection{1.0};
    int width = 0;
    int height = 0;
    int row_zero_ndc_y = 1;  ///< +1 or −1 (see the header comment)
    DepthKind depth = DepthKind::ViewZ;
    CullMode cull = CullMode::None;
};

/// Statistics of one pass.
struct RasterStats {
    long long triangles_in = 0;  ///< triangles submitted
    long long triangles_drawn =
        0;  ///< after clipping/culling: a small one covers a texel centre, else its box holds one
};

/// Rasterises every triangle of `scene` into a width×height float32 depth image (row-major,
/// row 0 on top; +inf where empty). Multithreaded over horizontal bands through parallelFor;
/// `exec.progress`, when set, is called with (bands done, bands) about 64 times a map.
/// Errors: InvalidArgument (non-positive or absurd size, |row_zero_ndc_y| ≠ 1).
Result<std::vector<float>> rasterizeDepth(const Scene& scene, const RasterView& view, const ExecOptions& exec = {},
                                          RasterStats* stats = nullptr);

/// The world-space ray through texel centre (i, j) of `view` (origin on the near plane for
/// orthographic views, the eye for perspective ones; unit direction). Used by the tests'
/// ray-cast oracle and by consumers that want to reproduce a texel exactly.
void texelRay(const RasterView& view, double i, double j, glm::dvec3& origin, glm::dvec3& direction);

}  // namespace probe
