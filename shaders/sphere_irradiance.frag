#version 330 core
// SPDX-License-Identifier: Apache-2.0
// Irradiance on a sphere, for the tests and the sheet: writes the interpolated unit normal,
// E from the matrices and E from the 9 coefficients into three RGBA32F targets.
#include "sh_irradiance.glsl"
in vec3 v_normal;
uniform mat4 u_sh_r;
uniform mat4 u_sh_g;
uniform mat4 u_sh_b;
uniform vec3 u_sh9[9];
layout(location = 0) out vec4 o_normal;
layout(location = 1) out vec4 o_e_matrices;
layout(location = 2) out vec4 o_e_sh9;
void main() {
    vec3 n = normalize(v_normal);
    o_normal = vec4(n, 1.0);
    o_e_matrices = vec4(probeIrradianceFromMatrices(u_sh_r, u_sh_g, u_sh_b, n), 1.0);
    o_e_sh9 = vec4(probeIrradianceFromSh9(u_sh9, n), 1.0);
}
