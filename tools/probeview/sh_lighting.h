// SPDX-License-Identifier: Apache-2.0
// The SH lighting probeview consumes: the `matrices` (E(n) = n^T M n) and the 9 `irradiance`
// coefficients of a shproject JSON (docs/shproject.md), in the glTF frame.
#pragma once

#include <array>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include <probe/error.h>
#include <probe/sun.h>

namespace probe::view {

struct ShLighting {
    std::array<glm::dmat4, 3> m{};           ///< per channel r, g, b; symmetric, so M[col][row] = M[row][col]
    std::array<glm::dvec3, 9> irradiance{};  ///< E_lm, l <= 2 (zero when the JSON has none)
    bool has_irradiance = false;
    glm::dmat3 transform{1.0};  ///< convention.transform: d_world = T d_layout of the input map
    /// The extracted sun (docs/sun.md#json) when the document has one; the SH are then the residual's.
    std::optional<Sun> sun;
};

/// Reads the SH document (ShDocument::parse, sh_document.h). Requires "matrices"; "irradiance"
/// (>= 9 RGB triples), convention.transform and a non-null "sun" are read when present.
/// Errors: those of ShDocument::parse, and InputInvalid without "matrices", all with `path` set.
Result<ShLighting> parseShLighting(const std::string& text, const std::string& path);

/// E(n) = n^T M n in double, n = (x, y, z, 1): the CPU oracle of the shaders.
glm::dvec3 evalLighting(const ShLighting& sh, const glm::dvec3& n);

/// E(n) = sum_lm E_lm Y_lm(n) for l <= 2 (docs/conventions.md#spherical-harmonics basis, polar axis +Z), in double.
glm::dvec3 evalLightingSh9(const ShLighting& sh, const glm::dvec3& n);

/// The matrices as float column-major arrays for glUniformMatrix4fv (symmetric).
glm::mat4 lightingMatrix(const ShLighting& sh, int channel);

}  // namespace probe::view
