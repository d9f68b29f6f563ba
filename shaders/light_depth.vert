#version 330 core
// SPDX-License-Identifier: Apache-2.0
// probeview --light-depth: world-space triangles seen from a light view.
in vec3 a_position;
uniform mat4 u_view;
uniform mat4 u_projection;
out vec3 v_view;   // view-space position: interpolated perspective-correctly
void main() {
    vec4 pv = u_view * vec4(a_position, 1.0);
    v_view = pv.xyz;
    gl_Position = u_projection * pv;
}
