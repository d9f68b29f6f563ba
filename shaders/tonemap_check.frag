#version 330 core
// SPDX-License-Identifier: Apache-2.0
// Test program for tonemap.glsl: a horizontal ramp of scene-linear values 0..u_max (grey, and a
// coloured ramp in the lower half) through probePbrNeutral and probeSrgbOetf.
#include "tonemap.glsl"
in vec2 v_uv;
uniform float u_max;
layout(location = 0) out vec4 o_color;
void main() {
    float x = v_uv.x * u_max;
    vec3 c = v_uv.y < 0.5 ? vec3(x) : vec3(x, 0.5 * x, 0.1 * x);
    o_color = vec4(probeSrgbOetf(probePbrNeutral(c)), 1.0);
}
