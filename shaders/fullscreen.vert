#version 330 core
// SPDX-License-Identifier: Apache-2.0
// A full-screen triangle (no vertex buffer needed: draw 3 vertices); v_uv in [0, 1]^2 over the viewport.
out vec2 v_uv;
void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    v_uv = 0.5 * p + 0.5;
    gl_Position = vec4(p, 0.0, 1.0);
}
