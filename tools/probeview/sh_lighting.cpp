// SPDX-License-Identifier: Apache-2.0
#include "sh_lighting.h"

#include <cmath>

#include <probe/sh_document.h>

namespace probe::view {

Result<ShLighting> parseShLighting(const std::string& text, const std::string& path) {
    Result<ShDocument> doc = ShDocument::parse(text);
    if (!doc) return makeError(doc.error().code, doc.error().message, path, doc.error().hint);
    if (!doc->matrices)
        return makeError(ErrorCode::InputInvalid, "no \"matrices\" object", path, ErrorHint::ShDocument);
    ShLighting sh;
    sh.m = doc->matrices->m;
    sh.transform = doc->convention.transform;
    if (doc->irradiance) {
        if (doc->irradiance->rgb.size() < 9)
            return makeError(ErrorCode::InputInvalid, "\"irradiance\" has fewer than 9 coefficients", path,
                             ErrorHint::ShDocument);
        for (size_t i = 0; i < 9; ++i) sh.irradiance[i] = doc->irradiance->rgb[i];
        sh.has_irradiance = true;
    }
    if (doc->sun) sh.sun = doc->sun->sun;
    return sh;
}

glm::dvec3 evalLighting(const ShLighting& sh, const glm::dvec3& n) {
    glm::dvec4 n4(n, 1.0);
    glm::dvec3 e;
    for (int c = 0; c < 3; ++c) e[c] = glm::dot(n4, sh.m[size_t(c)] * n4);
    return e;
}

glm::dvec3 evalLightingSh9(const ShLighting& sh, const glm::dvec3& n) {
    // Y_lm for l <= 2 with polar axis +Z, no Condon-Shortley phase (sh.h), full precision.
    const double pi = 3.14159265358979323846;
    const double k0 = 0.5 / std::sqrt(pi), k1 = std::sqrt(3.0 / (4.0 * pi)), k2 = std::sqrt(15.0 / (4.0 * pi)),
                 k20 = std::sqrt(5.0 / (16.0 * pi)), k22 = std::sqrt(15.0 / (16.0 * pi));
    const double x = n.x, y = n.y, z = n.z;
    const double ylm[9] = {k0,
                           k1 * y,
                           k1 * z,
                           k1 * x,
                           k2 * x * y,
                           k2 * y * z,
                           k20 * (3.0 * z * z - 1.0),
                           k2 * x * z,
                           k22 * (x * x - y * y)};
    glm::dvec3 e(0.0);
    for (int i = 0; i < 9; ++i) e += sh.irradiance[size_t(i)] * ylm[i];
    return e;
}

glm::mat4 lightingMatrix(const ShLighting& sh, int channel) { return glm::mat4(sh.m[size_t(channel)]); }

}  // namespace probe::view
