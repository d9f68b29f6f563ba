#version 330 core
// SPDX-License-Identifier: Apache-2.0
// probeview's scene shading (docs/probeview.md), one pass per term, added with GL_ONE/GL_ONE blending:
//   pass u_light < 0:  L_out = baseColor/pi * n^T M n   (and the G-buffer: world position, normal)
//   pass u_light = k:  L_out = baseColor/pi * V_k E_k   (and V_k in the mask target)
// With u_has_ibl (probeview --specular, docs/probeview.md#split-sum-shading) the SH pass is the
// split-sum IBL of ibl_specular.glsl: E/pi baseColor (1 - metallic) + P(r) (F0 A + B), and the
// light passes keep the diffuse lobe, baseColor (1 - metallic)/pi V_k E_k.
#include "sh_irradiance.glsl"
#include "ibl_specular.glsl"
#include "lights.glsl"
#include "shadow.glsl"

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;

uniform vec4 u_base_color;
uniform int u_has_texture;
uniform sampler2D u_base_texture;    // unit 0, sRGB-decoded by the uploader
uniform mat4 u_sh_r;
uniform mat4 u_sh_g;
uniform mat4 u_sh_b;
uniform int u_pass_light;            // -1: the SH pass
uniform int u_has_ibl;
uniform samplerCube u_ibl_radiance;  // unit 6
uniform sampler2D u_ibl_lut;         // unit 7
uniform float u_ibl_levels;
uniform float u_metallic;
uniform float u_roughness;
uniform int u_eye_ortho;             // 1: orthographic camera, v = u_eye_dir everywhere
uniform vec3 u_eye;                  // camera position (perspective)
uniform vec3 u_eye_dir;              // toward the camera (orthographic)

uniform ProbeLight u_lamp;
uniform int u_shadow_kind;           // 0 none, 1 2D map(s), 2 cube
uniform int u_filter;                // 0 hard, 1 pcf3, 2 pcf5, 3 poisson
uniform int u_cascades;              // number of 2D maps (1 unless cascaded)
uniform mat4 u_shadow_matrix[4];
uniform float u_texel_size[4];       // texelWorldSize or texelWorldSizePerMetre
uniform int u_perspective;           // spot map
uniform ProbeShadowBias u_bias[4];
uniform sampler2D u_shadow0;         // units 1..4
uniform sampler2D u_shadow1;
uniform sampler2D u_shadow2;
uniform sampler2D u_shadow3;
uniform samplerCube u_shadow_cube;   // unit 5
uniform mat4 u_camera_view;          // the cascades' camera
uniform vec4 u_split_far;

layout(location = 0) out vec4 o_radiance;
layout(location = 1) out vec4 o_mask;     // (V_k, 0, 0, 1) in light passes
layout(location = 2) out vec4 o_world;    // SH pass: (world position, 1)
layout(location = 3) out vec4 o_normal;   // SH pass: (shading normal, 1)

float filtered(sampler2D map, vec3 coord) {
    if (u_filter == 1) return probeShadowPcf(map, coord, 1);
    if (u_filter == 2) return probeShadowPcf(map, coord, 2);
    if (u_filter == 3) return probeShadowPoisson(map, coord, 2.0);
    return probeShadowHard(map, coord);
}

// Filter footprint in texels: a tap r texels from the centre sees the receiver's own plane up
// to r * s * tan(theta) deeper, so filtered lookups extend the slope term by r (hard: exactly
// the bias of docs/shadowbake.md#depth-comparison-and-bias).
float filterRadius() {
    return u_filter == 1 ? 1.0 : (u_filter == 2 || u_filter == 3) ? 2.0 : 0.0;
}

float visibility2d(int k, vec3 p, vec3 n, vec3 l) {
    ProbeShadowBias b = u_bias[k];
    b.slope += filterRadius();
    vec4 pb = probeShadowBiasedPoint(u_shadow_matrix[k], u_perspective != 0, u_texel_size[k], b, p, n, l);
    vec3 coord = probeShadowCoord(u_shadow_matrix[k], pb.xyz);
    coord.z -= pb.w;
    if (k == 0) return filtered(u_shadow0, coord);
    if (k == 1) return filtered(u_shadow1, coord);
    if (k == 2) return filtered(u_shadow2, coord);
    return filtered(u_shadow3, coord);
}

void main() {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;   // two-sided shading: the side the camera sees
    vec3 base = u_base_color.rgb;
    if (u_has_texture != 0) base *= texture(u_base_texture, v_uv).rgb;
    const float kInvPi = 0.31830988618379067;
    if (u_pass_light < 0) {
        vec3 e = probeIrradianceFromMatrices(u_sh_r, u_sh_g, u_sh_b, n);
        if (u_has_ibl != 0) {
            vec3 v = u_eye_ortho != 0 ? u_eye_dir : normalize(u_eye - v_world);
            vec3 f0 = probeF0(base, u_metallic);
            o_radiance = vec4(probeDiffuseIbl(e, base, u_metallic) +
                              probeSpecularIbl(u_ibl_radiance, u_ibl_lut, u_ibl_levels, n, v, f0, u_roughness), 1.0);
        } else {
            o_radiance = vec4(base * kInvPi * e, 1.0);
        }
        o_mask = vec4(0.0);
        o_world = vec4(v_world, 1.0);
        o_normal = vec4(n, 1.0);
        return;
    }
    vec3 l = probeLightDir(u_lamp, v_world);
    vec3 e = probeLightIrradiance(u_lamp, v_world, n);
    float v = 1.0;
    if (u_shadow_kind == 1) {
        int k = 0;
        if (u_cascades > 1) {
            k = probeSelectCascade(u_camera_view, v_world, u_split_far, u_cascades);
            if (k < 0) k = u_cascades - 1;
        }
        v = visibility2d(k, v_world, n, l);
    } else if (u_shadow_kind == 2) {
        v = probeShadowCube(u_shadow_cube, u_lamp.position, u_texel_size[0], u_bias[0], v_world, n);
    }
    float diffuse = u_has_ibl != 0 ? 1.0 - u_metallic : 1.0;
    o_radiance = vec4(base * (kInvPi * diffuse) * v * e, 0.0);
    o_mask = vec4(v, 0.0, 0.0, 0.0);
    o_world = vec4(0.0);
    o_normal = vec4(0.0);
}
