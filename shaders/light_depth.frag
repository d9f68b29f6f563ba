#version 330 core
// SPDX-License-Identifier: Apache-2.0
// probeview --light-depth: writes shadowbake's Z into an R32F colour target (not the depth
// buffer): -z_view for directional and spot maps, |p - light| for point-light faces.
in vec3 v_view;
uniform int u_radial;
layout(location = 0) out float o_depth;
void main() {
    o_depth = u_radial != 0 ? length(v_view) : -v_view.z;
}
