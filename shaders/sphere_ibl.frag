#version 330 core
// SPDX-License-Identifier: Apache-2.0
// A metallic-roughness sphere lit by split-sum IBL (ibl_specular.glsl) and, when u_has_sh, the SH
// diffuse term (sh_irradiance.glsl), seen along u_view_dir (orthographic): writes the interpolated
// unit normal and the outgoing radiance into two RGBA32F targets.
#include "sh_irradiance.glsl"
#include "ibl_specular.glsl"
in vec3 v_normal;
uniform samplerCube u_radiance;
uniform sampler2D u_lut;
uniform float u_levels;
uniform vec3 u_view_dir;  // toward the viewer
uniform vec3 u_base_color;
uniform float u_metallic;
uniform float u_roughness;
uniform int u_has_sh;
uniform mat4 u_sh_r;
uniform mat4 u_sh_g;
uniform mat4 u_sh_b;
layout(location = 0) out vec4 o_normal;
layout(location = 1) out vec4 o_radiance;
void main() {
    vec3 n = normalize(v_normal);
    vec3 f0 = probeF0(u_base_color, u_metallic);
    vec3 l = probeSpecularIbl(u_radiance, u_lut, u_levels, n, u_view_dir, f0, u_roughness);
    if (u_has_sh != 0) l += probeDiffuseIbl(probeIrradianceFromMatrices(u_sh_r, u_sh_g, u_sh_b, n), u_base_color, u_metallic);
    o_normal = vec4(n, 1.0);
    o_radiance = vec4(l, 1.0);
}
