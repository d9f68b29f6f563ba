// SPDX-License-Identifier: Apache-2.0
// probe: split-sum image-based lighting of a metallic-roughness material — reference consumer code
// for `specular`'s radiance cube and BRDF table (docs/specular.md, docs/probeview.md#split-sum-shading).
//
// Inputs: `radiance` the prefiltered cube of `specular` (GL face order and orientation,
// docs/conventions.md; level k of `levels` has perceptual roughness k / (levels - 1)), uploaded
// with every level, LINEAR_MIPMAP_LINEAR / LINEAR, CLAMP_TO_EDGE; `lut` the `specular --lut` table
// of kind ggx (R = A, G = B at u = n.v, v = perceptual roughness; rows in file order, so row 0 is
// t = 0), LINEAR, CLAMP_TO_EDGE. n, v unit world-space vectors (v toward the viewer).
//
// Copy this file into an engine as is (no #version line; GLSL 3.30 core / ES 3.00 and later).

// F0 of the glTF metallic-roughness model: 0.04 for dielectrics, the base colour for metals.
vec3 probeF0(vec3 baseColor, float metallic) { return mix(vec3(0.04), baseColor, metallic); }

// The prefiltered radiance in direction r at perceptual roughness `roughness`: LOD =
// roughness * (levels - 1), linear between the two levels around it, each bilinear within its face.
vec3 probePrefilteredRadiance(samplerCube radiance, float levels, vec3 r, float roughness) {
    float lod = clamp(roughness, 0.0, 1.0) * (levels - 1.0);
    float l0 = floor(lod);
    float l1 = min(l0 + 1.0, levels - 1.0);
    return mix(textureLod(radiance, r, l0).rgb, textureLod(radiance, r, l1).rgb, lod - l0);
}

// Specular radiance: prefiltered radiance at the reflection vector times (F0 A + B) from the table
// at (n.v, roughness).
vec3 probeSpecularIbl(samplerCube radiance, sampler2D lut, float levels, vec3 n, vec3 v, vec3 f0, float roughness) {
    float nv = clamp(dot(n, v), 0.0, 1.0);
    vec2 ab = texture(lut, vec2(nv, roughness)).rg;
    return probePrefilteredRadiance(radiance, levels, reflect(-v, n), roughness) * (f0 * ab.x + ab.y);
}

// Diffuse radiance from the irradiance E(n) (sh_irradiance.glsl): E / pi x base colour x (1 - metallic).
vec3 probeDiffuseIbl(vec3 e, vec3 baseColor, float metallic) {
    return e * (1.0 / 3.14159265358979324) * baseColor * (1.0 - metallic);
}
