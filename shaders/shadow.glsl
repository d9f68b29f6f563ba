// SPDX-License-Identifier: Apache-2.0
// probe: shadow-map lookups for shadowbake's maps — reference consumer code.
//
// Conventions (docs/shadowbake.md): the maps store Z = -z_view (directional, cascade and
// spot maps) or |p - lightPos| (point-light cube faces), +inf where empty; upload each EXR as a
// float texture with its rows in file order (row 0 = texture t = 0) and NEAREST filtering; the
// six faces of a point light upload unchanged as a GL cube map. shadowMatrix S (JSON, column
// major: glUniformMatrix4fv(..., GL_FALSE, S)) gives q = S p, (u, v) = q.xy / q.w, and the
// depth to compare with Z is q.z. Visibility 1 = lit, 0 = in shadow.
//
// Bias (docs/shadowbake.md), with the JSON's `bias` {constant (m), slope (texels), normal (texels)} and
// s(p) = texelWorldSize (directional, cascade) or texelWorldSizePerMetre * depth (spot, point):
//   p' = p + n * normal * s(p);  lit when depth(p') - (constant + slope * s(p) * min(tan(theta), 10)) <= Z(p')
// where theta is the angle between the unit normal n and the unit direction to the light.
// Filtered lookups (PCF, Poisson) should add their footprint radius in texels to `slope`: a tap
// r texels away from the centre sees the receiver's own plane up to r * s * tan(theta) deeper.
//
// Copy this file into an engine as is (no #version line; GLSL 3.30 core and later).

struct ProbeShadowBias {
    float constant;   // metres
    float slope;      // texels
    float normal;     // texels
};

// min(tan(theta), 10) from cos(theta) = dot(n, l).
float probeShadowTanTheta(float cos_theta) {
    float c = clamp(cos_theta, 1e-4, 1.0);
    return min(sqrt(max(1.0 - c * c, 0.0)) / c, 10.0);
}

// Map coordinates and compared depth of world point p: (u, v, depth).
vec3 probeShadowCoord(mat4 shadow_matrix, vec3 p) {
    vec4 q = shadow_matrix * vec4(p, 1.0);
    return vec3(q.xy / q.w, q.z);
}

// The offset point and the depth bias of docs/shadowbake.md for a directional/cascade map (perspective =
// false, s = texel_size) or a spot map (perspective = true, s = texel_size * depth(p)).
// Returns p' in xyz and the depth bias in w.
vec4 probeShadowBiasedPoint(mat4 shadow_matrix, bool perspective, float texel_size, ProbeShadowBias bias,
                            vec3 p, vec3 n, vec3 l) {
    float s = texel_size;
    if (perspective) s *= (shadow_matrix * vec4(p, 1.0)).w;  // q.w = -z_view = view depth
    vec3 p_offset = p + n * (bias.normal * s);
    float depth_bias = bias.constant + bias.slope * s * probeShadowTanTheta(dot(n, l));
    return vec4(p_offset, depth_bias);
}

// One hard comparison at map coordinates uv (outside the map: lit).
float probeShadowTap(sampler2D map, vec2 uv, float depth) {
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return 1.0;
    return depth <= texture(map, uv).r ? 1.0 : 0.0;
}

// Hard shadow (1 tap).
float probeShadowHard(sampler2D map, vec3 coord) {
    return probeShadowTap(map, coord.xy, coord.z);
}

// Percentage-closer filtering over a (2r+1)^2 block of texel centres around coord.xy:
// r = 1 is PCF 3x3, r = 2 is PCF 5x5.
float probeShadowPcf(sampler2D map, vec3 coord, int r) {
    vec2 texel = 1.0 / vec2(textureSize(map, 0));
    float sum = 0.0;
    for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x) sum += probeShadowTap(map, coord.xy + vec2(x, y) * texel, coord.z);
    return sum / float((2 * r + 1) * (2 * r + 1));
}

// 16-tap Poisson-disk PCF of radius `radius_texels` (a fixed disk: no noise, deterministic).
float probeShadowPoisson(sampler2D map, vec3 coord, float radius_texels) {
    const vec2 kDisk[16] = vec2[16](
        vec2(-0.94201624, -0.39906216), vec2(0.94558609, -0.76890725), vec2(-0.09418410, -0.92938870),
        vec2(0.34495938, 0.29387760), vec2(-0.91588581, 0.45771432), vec2(-0.81544232, -0.87912464),
        vec2(-0.38277543, 0.27676845), vec2(0.97484398, 0.75648379), vec2(0.44323325, -0.97511554),
        vec2(0.53742981, -0.47373420), vec2(-0.26496911, -0.41893023), vec2(0.79197514, 0.19090188),
        vec2(-0.24188840, 0.99706507), vec2(-0.81409955, 0.91437590), vec2(0.19984126, 0.78641367),
        vec2(0.14383161, -0.14100790));
    vec2 texel = radius_texels / vec2(textureSize(map, 0));
    float sum = 0.0;
    for (int i = 0; i < 16; ++i) sum += probeShadowTap(map, coord.xy + kDisk[i] * texel, coord.z);
    return sum / 16.0;
}

// Moment maps (shadowbake --moments): t = (Z - near) / (far - near) of the receiver.
float probeShadowMomentT(float depth, float near_plane, float far_plane) {
    return clamp((depth - near_plane) / (far_plane - near_plane), 0.0, 1.0);
}

// VSM (Donnelly & Lauritzen 2006): channels M1 = t, M2 = t^2 (blurred), sampled with LINEAR
// filtering. Chebyshev's upper bound, with a minimum variance and light-bleeding reduction
// (the part of the bound below `bleed` is cut off; 0 = none).
float probeShadowVsm(vec2 moments, float t, float min_variance, float bleed) {
    if (t <= moments.x) return 1.0;
    float variance = max(moments.y - moments.x * moments.x, min_variance);
    float d = t - moments.x;
    float p_max = variance / (variance + d * d);
    return clamp((p_max - bleed) / (1.0 - bleed), 0.0, 1.0);
}

// ESM (Annen et al. 2008): channel E = exp(c * t_occluder), c = the EXR's esmExponent.
float probeShadowEsm(float e_map, float t, float c) {
    return clamp(e_map * exp(-c * t), 0.0, 1.0);
}

// Point lights: the six radial-distance faces as one cube map, looked up with p' - lightPos.
// s(p) = texelWorldSizePerMetre * |p - lightPos|.
float probeShadowCube(samplerCube map, vec3 light_pos, float texel_size_per_metre, ProbeShadowBias bias,
                      vec3 p, vec3 n) {
    vec3 to_light = light_pos - p;
    float dist = length(to_light);
    float s = texel_size_per_metre * dist;
    vec3 p_offset = p + n * (bias.normal * s);
    float depth_bias = bias.constant + bias.slope * s * probeShadowTanTheta(dot(n, to_light / dist));
    vec3 d = p_offset - light_pos;
    return length(d) - depth_bias <= texture(map, d).r ? 1.0 : 0.0;
}

// Cascade selection: the first cascade whose [splitNear, splitFar) holds the view depth of p
// in the camera the cascades were fitted to (-z of camera_view * p); -1 beyond the last.
int probeSelectCascade(mat4 camera_view, vec3 p, vec4 split_far, int count) {
    float depth = -(camera_view * vec4(p, 1.0)).z;
    for (int i = 0; i < 4; ++i)
        if (i < count && depth < split_far[i]) return i;
    return -1;
}
