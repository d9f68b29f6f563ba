// SPDX-License-Identifier: Apache-2.0
// probe: KHR_lights_punctual irradiance E_k at a surface point (docs/probeview.md) — reference consumer code.
//   directional: intensity (lux) * colour * max(0, n.l)
//   point/spot:  intensity (candela) * colour * max(0, n.l) * max(min(1 - (d/range)^4, 1), 0) / d^2
//   spot:        times the smooth cone factor of KHR_lights_punctual.
// `direction` is the direction the light travels (the node's -Z); range <= 0 means infinite.

const int PROBE_LIGHT_DIRECTIONAL = 0;
const int PROBE_LIGHT_POINT = 1;
const int PROBE_LIGHT_SPOT = 2;

struct ProbeLight {
    int type;
    vec3 color;
    float intensity;
    vec3 position;
    vec3 direction;
    float range;
    float inner_cone;   // radians
    float outer_cone;   // radians
};

// Unit direction from p toward the light.
vec3 probeLightDir(ProbeLight light, vec3 p) {
    return light.type == PROBE_LIGHT_DIRECTIONAL ? -light.direction : normalize(light.position - p);
}

vec3 probeLightIrradiance(ProbeLight light, vec3 p, vec3 n) {
    vec3 l = probeLightDir(light, p);
    vec3 e = light.intensity * light.color * max(dot(n, l), 0.0);
    if (light.type == PROBE_LIGHT_DIRECTIONAL) return e;
    float d = length(light.position - p);
    float range_factor = 1.0;
    if (light.range > 0.0) {
        float r = d / light.range;
        range_factor = max(min(1.0 - r * r * r * r, 1.0), 0.0);
    }
    e *= range_factor / (d * d);
    if (light.type == PROBE_LIGHT_SPOT) {
        float cos_outer = cos(light.outer_cone), cos_inner = cos(light.inner_cone);
        float scale = 1.0 / max(0.001, cos_inner - cos_outer);
        float offset = -cos_outer * scale;
        float cd = dot(light.direction, -l);
        float a = clamp(cd * scale + offset, 0.0, 1.0);
        e *= a * a;
    }
    return e;
}
