// SPDX-License-Identifier: Apache-2.0
// probe: diffuse irradiance from spherical harmonics — reference consumer code.
//
// Conventions (docs/conventions.md#world-frame, #spherical-harmonics): glTF world frame (right-handed, +Y up); n is a unit world-space
// normal. Both functions return the irradiance E(n) = integral of L(w) max(0, n.w) dw (a white
// furnace of radiance 1 gives pi). A Lambertian surface of albedo `baseColor` reflects
// L_out = baseColor / pi * E(n).
//
// Copy this file into an engine as is (no #version line; GLSL 3.30 core / ES 3.00 and later).

// From shproject's "matrices" (Ramamoorthi & Hanrahan 2001): E_c(n) = n4^T M_c n4, n4 = (n, 1).
// The JSON gives each M_c as 4 rows; the matrices are symmetric, so uploading them row by row
// or column by column (glUniformMatrix4fv with transpose GL_FALSE) gives the same mat4.
vec3 probeIrradianceFromMatrices(mat4 m_r, mat4 m_g, mat4 m_b, vec3 n) {
    vec4 n4 = vec4(n, 1.0);
    return vec3(dot(n4, m_r * n4), dot(n4, m_g * n4), dot(n4, m_b * n4));
}

// From shproject's 9 "irradiance" coefficients E_lm (index l(l+1)+m): real SH without the
// Condon-Shortley phase, polar axis +Z (docs/conventions.md#spherical-harmonics), constants at full precision.
vec3 probeIrradianceFromSh9(vec3 e[9], vec3 n) {
    const float k0 = 0.28209479177387814;   // 1/(2 sqrt(pi))
    const float k1 = 0.48860251190291992;   // sqrt(3/(4 pi))
    const float k2 = 1.0925484305920792;    // sqrt(15/(4 pi))
    const float k20 = 0.31539156525252005;  // sqrt(5/(16 pi))
    const float k22 = 0.54627421529603959;  // sqrt(15/(16 pi))
    return e[0] * k0
         + e[1] * (k1 * n.y) + e[2] * (k1 * n.z) + e[3] * (k1 * n.x)
         + e[4] * (k2 * n.x * n.y) + e[5] * (k2 * n.y * n.z)
         + e[6] * (k20 * (3.0 * n.z * n.z - 1.0))
         + e[7] * (k2 * n.x * n.z) + e[8] * (k22 * (n.x * n.x - n.y * n.y));
}
