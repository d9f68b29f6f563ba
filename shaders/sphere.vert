#version 330 core
// SPDX-License-Identifier: Apache-2.0
// A unit sphere (positions = normals, world space) seen through u_view_proj.
in vec3 a_position;
in vec3 a_normal;
uniform mat4 u_view_proj;
out vec3 v_normal;
void main() {
    v_normal = a_normal;
    gl_Position = u_view_proj * vec4(a_position, 1.0);
}
