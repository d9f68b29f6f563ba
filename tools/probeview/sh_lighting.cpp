// SPDX-License-Identifier: Apache-2.0
#include "sh_lighting.h"

#include <cmath>

#include <nlohmann/json.hpp>

namespace probe::view {

using nlohmann::json;

static bool finiteNumber(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

Result<ShLighting> parseShLighting(const std::string& text, const std::string& path) {
    json j;
    try {
        j = json::parse(text);
    } catch (const std::exception& e) {
        return makeError(ErrorCode::InputInvalid, std::string("not valid JSON (") + e.what() + ")", path);
    }
    auto bad = [&](const std::string& what) {
        return makeError(ErrorCode::InputInvalid, what + " (expected shproject's JSON output, docs/shproject.md)",
                         path);
    };
    if (!j.is_object() || !j.contains("matrices") || !j["matrices"].is_object()) return bad("no \"matrices\" object");
    ShLighting sh;
    const char* names[3] = {"r", "g", "b"};
    for (int c = 0; c < 3; ++c) {
        const json& mj = j["matrices"].value(names[c], json());
        if (!mj.is_array() || mj.size() != 4)
            return bad(std::string("\"matrices\".\"") + names[c] + "\" is not a 4x4 array");
        for (int r = 0; r < 4; ++r) {
            const json& row = mj[size_t(r)];
            if (!row.is_array() || row.size() != 4)
                return bad(std::string("\"matrices\".\"") + names[c] + "\" row " + std::to_string(r) +
                           " is not 4 numbers");
            for (int k = 0; k < 4; ++k) {
                if (!finiteNumber(row[size_t(k)]))
                    return bad(std::string("\"matrices\".\"") + names[c] + "\"[" + std::to_string(r) + "][" +
                               std::to_string(k) + "] is not a finite number");
                sh.m[size_t(c)][k][r] = row[size_t(k)].get<double>();  // glm: [col][row]
            }
        }
    }
    if (j.contains("convention") && j["convention"].is_object() && j["convention"].contains("transform")) {
        const json& t = j["convention"]["transform"];
        if (!t.is_array() || t.size() != 3) return bad("\"convention\".\"transform\" is not a 3x3 array");
        for (int r = 0; r < 3; ++r) {
            if (!t[size_t(r)].is_array() || t[size_t(r)].size() != 3)
                return bad("\"convention\".\"transform\" is not a 3x3 array");
            for (int k = 0; k < 3; ++k) {
                if (!finiteNumber(t[size_t(r)][size_t(k)])) return bad("\"convention\".\"transform\" has a non-number");
                sh.transform[k][r] = t[size_t(r)][size_t(k)].get<double>();  // rows in JSON, glm [col][row]
            }
        }
    }
    if (j.contains("irradiance")) {
        const json& e = j["irradiance"];
        if (!e.is_array() || e.size() < 9) return bad("\"irradiance\" has fewer than 9 coefficients");
        for (int i = 0; i < 9; ++i) {
            const json& t = e[size_t(i)];
            if (!t.is_array() || t.size() != 3 || !finiteNumber(t[0]) || !finiteNumber(t[1]) || !finiteNumber(t[2]))
                return bad("\"irradiance\"[" + std::to_string(i) + "] is not 3 finite numbers");
            sh.irradiance[size_t(i)] = glm::dvec3(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
        }
        sh.has_irradiance = true;
    }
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
