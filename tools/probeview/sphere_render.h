// SPDX-License-Identifier: Apache-2.0
// GL rendering of SH irradiance on a unit sphere (the E(n) test and the sheet's spheres).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include <probe/error.h>

#include "gl_util.h"
#include "sh_lighting.h"

namespace probe::view {

/// The three float RGBA images of one sphere render, row 0 on top, size x size pixels.
/// Covered pixels have alpha 1 in every image, the background alpha 0.
struct SphereImages {
    int size = 0;
    std::vector<float> normal;      ///< (n, 1): the shader's normalised interpolated normal
    std::vector<float> e_matrices;  ///< (E(n) from n^T M n, 1)
    std::vector<float> e_sh9;       ///< (E(n) from the 9 coefficients, 1)
};

/// Renders the unit sphere orthographically, filling the image (radius = size/2 pixels), seen
/// from direction `eye` (unit, the sphere's point facing the viewer), with `up` as image up.
/// Needs a current context (OsMesaContext). Errors: InvalidArgument (shader/FBO failure).
Result<SphereImages> renderIrradianceSphere(const ShLighting& sh, int size, const glm::dvec3& eye = {0, 0, 1},
                                            const glm::dvec3& up = {0, 1, 0});

/// Draws the unit sphere (positions = normals, attribute 0 and 1) with `prog` (already in use),
/// setting its u_view_proj: orthographic, filling the viewport, seen from direction `eye` with `up`
/// as image up; depth test on, culling and blending off.
void drawUnitSphere(const GlProgram& prog, const glm::dvec3& eye, const glm::dvec3& up);

}  // namespace probe::view
