// SPDX-License-Identifier: Apache-2.0
// Engine profiles of SH lighting (docs/profiles.md). Every profile is a per-coefficient scaling of the
// glTF-frame radiance L_i (bands 0..2) or, for glsl/hlsl, the Ramamoorthi-Hanrahan matrices.
// The factors come from the consumers' own decoders (docs/profiles.md cites each one):
// - three.js SphericalHarmonics3.getIrradianceAt: E = sum A_l L_i Y_i with its 6-digit
//   constants, so it takes the radiance itself (f = 1);
// - glTF EXT_lights_image_based stores irradiance in the Condon-Shortley basis (f = A_l s_i),
//   which Babylon.js reads with FromArray -> convertIrradianceToLambertianRadiance (1/pi) ->
//   preScaleForRendering (s_i K_i) and the polynomial of harmonicsFunctions.fx: E/pi;
// - Babylon.js in its left-handed scene (x = -x_glTF) through preScaledHarmonics:
//   f = (A_l/pi) s_i m_x,i;
// - Filament's Irradiance_SphericalHarmonics evaluates sum f_i P_i(n) with the bare polynomials
//   P = 1, y, z, x, yx, yz, 3z^2-1, zx, x^2-y^2: f = K_i A_l/pi gives E/pi;
// - Unity's SphericalHarmonicsL2 holds the same "normalised" numbers (K_i A_l/pi, in Unity's
//   frame), and GetShaderConstantsFromNormalizedSH packs them into unity_SHAr..unity_SHC for
//   ShadeSH9 (E/pi).
#include <probe/sh_profiles.h>

#include <cmath>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

namespace probe {
namespace {

constexpr double kPi = std::numbers::pi;

constexpr std::array<std::string_view, 8> kProfileNames = {"json",     "threejs", "gltf", "babylon",
                                                           "filament", "unity",   "glsl", "hlsl"};

// cmgen's outputSh names: "L" + l + m, so the negative orders read "L1-1", "L2-2", "L2-1".
constexpr std::array<std::string_view, 9> kFilamentNames = {"L00",  "L1-1", "L10", "L11", "L2-2",
                                                            "L2-1", "L20",  "L21", "L22"};

constexpr int bandOf(int i) { return i == 0 ? 0 : (i < 4 ? 1 : 2); }

// Positive basis constants K_i of sh.h's l <= 2 polynomials (Y_i = K_i P_i).
std::array<double, 9> basisConstants() {
    const double k0 = std::sqrt(1.0 / (4.0 * kPi));
    const double k1 = std::sqrt(3.0 / (4.0 * kPi));
    const double k2 = std::sqrt(15.0 / (4.0 * kPi));
    const double k20 = std::sqrt(5.0 / (16.0 * kPi));
    const double k22 = std::sqrt(15.0 / (16.0 * kPi));
    return {k0, k1, k1, k1, k2, k2, k20, k2, k22};
}

double condonShortleySign(int i) { return (i == 1 || i == 3 || i == 5 || i == 7) ? -1.0 : 1.0; }
double mirrorXSign(int i) { return (i == 3 || i == 4 || i == 7) ? -1.0 : 1.0; }
double mirrorZSign(int i) { return (i == 2 || i == 5 || i == 7) ? -1.0 : 1.0; }

// Round-trip, locale-independent text of a double. nlohmann's serializer prints the shortest
// representation that reads back exactly and always keeps a '.' or an exponent ("1.0",
// "1e-05"), so every number is also a valid GLSL/HLSL float literal.
std::string num(double v) { return nlohmann::json(v).dump(); }

nlohmann::ordered_json rgbArray(const glm::dvec3& c) { return nlohmann::ordered_json::array({c.r, c.g, c.b}); }

// f_i * L_i for i = 0..8.
std::array<glm::dvec3, 9> scaled(const ShCoeffs& radiance, const std::array<double, 9>& f) {
    std::array<glm::dvec3, 9> out{};
    for (int i = 0; i < 9; ++i) out[i] = f[i] * radiance.rgb[i];
    return out;
}

nlohmann::ordered_json coefficientList(const std::array<glm::dvec3, 9>& c) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const auto& v : c) a.push_back(rgbArray(v));
    return a;
}

// Unity's GetShaderConstantsFromNormalizedSH (SphericalHarmonicsL2 -> ShadeSH9 constants):
// SHA = (sh3, sh1, sh2, sh0 - sh6) dotted with (n, 1); SHB = (sh4, sh5, 3 sh6, sh7) dotted with
// (xy, yz, zz, zx); SHC = (sh8 r, g, b, 1) times x^2 - y^2. The L20 polynomial 3z^2 - 1 is split
// between SHB.z and SHA.w.
nlohmann::ordered_json unityData(const std::array<glm::dvec3, 9>& sh) {
    nlohmann::ordered_json d;
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int c = 0; c < 3; ++c) {
        nlohmann::ordered_json row = nlohmann::ordered_json::array();
        for (int i = 0; i < 9; ++i) row.push_back(sh[i][c]);
        rows.push_back(row);
    }
    d["sh"] = rows;
    const char* a_names[3] = {"SHAr", "SHAg", "SHAb"};
    const char* b_names[3] = {"SHBr", "SHBg", "SHBb"};
    for (int c = 0; c < 3; ++c)
        d[a_names[c]] = nlohmann::ordered_json::array({sh[3][c], sh[1][c], sh[2][c], sh[0][c] - sh[6][c]});
    for (int c = 0; c < 3; ++c)
        d[b_names[c]] = nlohmann::ordered_json::array({sh[4][c], sh[5][c], 3.0 * sh[6][c], sh[7][c]});
    d["SHC"] = nlohmann::ordered_json::array({sh[8].r, sh[8].g, sh[8].b, 1.0});
    return d;
}

std::string filamentText(const std::array<glm::dvec3, 9>& sh) {
    std::string out;
    for (int i = 0; i < 9; ++i) {
        // Appended piecewise: GCC 12 reports a false -Wrestrict on "(" + std::string.
        out += '(';
        out += num(sh[i].r);
        out += ", ";
        out += num(sh[i].g);
        out += ", ";
        out += num(sh[i].b);
        out += "); // ";
        out += kFilamentNames[i];
        out += ", irradiance, pre-scaled base\n";
    }
    return out;
}

// The 16 entries of a matrix in the order a constructor lists them: GLSL mat4(...) takes
// columns, HLSL float4x4(...) rows. (The matrices are symmetric, but the order is kept honest.)
std::string matrixLiteral(const glm::dmat4& m, bool column_major, const std::string& indent) {
    std::string out;
    for (int a = 0; a < 4; ++a) {
        out += indent;
        for (int b = 0; b < 4; ++b) {
            const double v = column_major ? m[a][b] : m[b][a];
            out += num(v);
            if (a != 3 || b != 3) out += b == 3 ? "," : ", ";
        }
        out += "\n";
    }
    return out;
}

std::string shaderText(const ShCoeffs& radiance, bool glsl, const std::string& prefix) {
    const IrradianceMatrices mats = irradianceMatrices(radiance);
    const std::string names[3] = {prefix + "Mr", prefix + "Mg", prefix + "Mb"};
    const std::string fn = prefix + "Irradiance";
    const std::string vec3 = glsl ? "vec3" : "float3";
    const std::string vec4 = glsl ? "vec4" : "float4";
    const std::string mat4 = glsl ? "mat4" : "float4x4";
    const std::string qual = glsl ? "const " : "static const ";
    std::string out;
    out += "// " + fn + "(n): diffuse irradiance E(n) of an environment, generated by shproject.\n";
    out += "// Ramamoorthi & Hanrahan 2001: E(n) = v^T M v with v = (n, 1), one symmetric 4x4 matrix\n";
    out += "// per colour channel. n: unit world-space normal in the glTF frame (right-handed, +Y up).\n";
    out += "// Returns E itself; a Lambertian surface of albedo rho reflects rho * E / pi.\n";
    out += vec3 + " " + fn + "(" + vec3 + " n) {\n";
    for (int c = 0; c < 3; ++c) {
        out += "    " + qual + mat4 + " " + names[c] + " = " + mat4 + "(\n";
        out += matrixLiteral(mats.m[c], glsl, "        ");
        out += "    );\n";
    }
    out += "    " + vec4 + " v = " + vec4 + "(n, 1.0);\n";
    if (glsl) {
        out += "    return vec3(dot(v, " + names[0] + " * v), dot(v, " + names[1] + " * v), dot(v, " + names[2] +
               " * v));\n";
    } else {
        out += "    return float3(dot(v, mul(" + names[0] + ", v)), dot(v, mul(" + names[1] + ", v)), dot(v, mul(" +
               names[2] + ", v)));\n";
    }
    out += "}\n";
    return out;
}

}  // namespace

std::optional<ShProfile> parseShProfile(std::string_view name) {
    for (size_t k = 0; k < kProfileNames.size(); ++k)
        if (name == kProfileNames[k]) return static_cast<ShProfile>(k);
    return std::nullopt;
}

std::string_view shProfileName(ShProfile p) { return kProfileNames[static_cast<size_t>(p)]; }

bool shProfileIsJson(ShProfile p) { return p != ShProfile::Filament && p != ShProfile::Glsl && p != ShProfile::Hlsl; }

std::optional<LatLongReading> shProfileReading(ShProfile p) {
    switch (p) {
        case ShProfile::ThreeJs:
        case ShProfile::Gltf:
            return LatLongReading{LatLongConvention::Gltf, 0.0};
        case ShProfile::Babylon:
            return LatLongReading{LatLongConvention::Gltf, -90.0};
        case ShProfile::Filament:
            return LatLongReading{LatLongConvention::OpenExr, 0.0};
        default:
            break;
    }
    return std::nullopt;
}

std::optional<UnityFrame> parseUnityFrame(std::string_view name) {
    if (name == "gltf-import") return UnityFrame::GltfImport;
    if (name == "skybox") return UnityFrame::Skybox;
    return std::nullopt;
}

std::string_view unityFrameName(UnityFrame f) { return f == UnityFrame::Skybox ? "skybox" : "gltf-import"; }

std::array<double, 9> shProfileFactors(ShProfile p, UnityFrame frame) {
    std::array<double, 9> f{};
    const std::array<double, 9> k = basisConstants();
    for (int i = 0; i < 9; ++i) {
        const double a = irradianceFactor(bandOf(i));
        switch (p) {
            case ShProfile::Json:
            case ShProfile::ThreeJs:
                f[i] = 1.0;
                break;
            case ShProfile::Gltf:
                f[i] = a * condonShortleySign(i);
                break;
            case ShProfile::Babylon:
                f[i] = a / kPi * condonShortleySign(i) * mirrorXSign(i);
                break;
            case ShProfile::Filament:
                f[i] = k[i] * a / kPi;
                break;
            case ShProfile::Unity:
                f[i] = k[i] * a / kPi * (frame == UnityFrame::Skybox ? mirrorZSign(i) : mirrorXSign(i));
                break;
            case ShProfile::Glsl:
            case ShProfile::Hlsl:
                f[i] = 0.0;
                break;
        }
    }
    return f;
}

namespace {

Status checkProfileInput(ShProfile p, const ShCoeffs& radiance) {
    if (radiance.order < 2)
        return makeError(ErrorCode::InvalidArgument, "the " + std::string(shProfileName(p)) +
                                                         " profile needs SH order 2 or higher (got " +
                                                         std::to_string(radiance.order) + ")");
    if (radiance.rgb.size() < static_cast<size_t>(shCoeffCount(radiance.order)))
        return makeError(ErrorCode::InvalidArgument, "SH coefficient set has fewer entries than its order needs");
    for (int i = 0; i < 9; ++i)
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(radiance.rgb[i][c]))
                return makeError(ErrorCode::InvalidArgument, "SH coefficient " + std::to_string(i) + " is not finite");
    return {};
}

}  // namespace

Result<nlohmann::ordered_json> shProfileData(ShProfile p, const ShCoeffs& radiance, UnityFrame frame) {
    PROBE_TRY(checkProfileInput(p, radiance));
    const std::array<glm::dvec3, 9> c = scaled(radiance, shProfileFactors(p, frame));
    switch (p) {
        case ShProfile::Json:
        case ShProfile::Babylon:
            return coefficientList(c);
        case ShProfile::ThreeJs: {
            nlohmann::ordered_json a = nlohmann::ordered_json::array();
            for (const auto& v : c) {
                a.push_back(v.r);
                a.push_back(v.g);
                a.push_back(v.b);
            }
            return a;
        }
        case ShProfile::Gltf: {
            nlohmann::ordered_json d;
            d["irradianceCoefficients"] = coefficientList(c);
            d["intensity"] = 1.0;
            d["rotation"] = nlohmann::ordered_json::array({0.0, 0.0, 0.0, 1.0});
            return d;
        }
        case ShProfile::Unity:
            return unityData(c);
        default:
            break;
    }
    return makeError(ErrorCode::InvalidArgument, "the " + std::string(shProfileName(p)) + " profile is text, not JSON");
}

glm::dvec4 rotationBetween(const glm::dvec3& from, const glm::dvec3& to) {
    const double c = glm::dot(from, to);
    if (c < -1.0 + 1e-12) {
        const glm::dvec3 any = std::abs(from.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        const glm::dvec3 axis = glm::normalize(glm::cross(from, any));
        return {axis.x, axis.y, axis.z, 0.0};
    }
    const glm::dvec3 v = glm::cross(from, to);
    const glm::dvec4 q(v.x, v.y, v.z, 1.0 + c);
    return q / glm::length(q);
}

Result<nlohmann::ordered_json> shProfileSun(ShProfile p, const Sun& sun, UnityFrame frame) {
    using oj = nlohmann::ordered_json;
    auto v3 = [](const glm::dvec3& v) { return oj::array({v.x, v.y, v.z}); };
    auto v4 = [](const glm::dvec4& v) { return oj::array({v.x, v.y, v.z, v.w}); };
    const glm::dvec3 d = sun.direction();
    switch (p) {
        case ShProfile::Gltf: {
            // A directional light shines along its node's local -Z (KHR_lights_punctual).
            oj light = {
                {"name", "sun"}, {"type", "directional"}, {"color", v3(sun.color())}, {"intensity", sun.intensity()}};
            oj node = {{"name", "sun"},
                       {"rotation", v4(rotationBetween(glm::dvec3(0, 0, -1), d))},
                       {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}};
            return oj{{"KHR_lights_punctual", {{"lights", oj::array({light})}}}, {"node", node}};
        }
        case ShProfile::ThreeJs:
            return oj{{"type", "DirectionalLight"},
                      {"color", v3(sun.color())},
                      {"intensity", sun.intensity()},
                      {"position", v3(sun.to_sun)},
                      {"target", v3(glm::dvec3(0.0))}};
        case ShProfile::Babylon:
            // The left-handed scene of the babylon profile: x mirrored (docs/profiles.md).
            return oj{{"type", "DirectionalLight"},
                      {"direction", v3(glm::dvec3(-d.x, d.y, d.z))},
                      {"diffuse", v3(sun.color())},
                      {"intensity", sun.intensity()}};
        case ShProfile::Unity: {
            // A Unity light shines along its local +Z; the frame mirrors x (gltf-import) or z (skybox).
            const glm::dvec3 f = frame == UnityFrame::Skybox ? glm::dvec3(d.x, d.y, -d.z) : glm::dvec3(-d.x, d.y, d.z);
            return oj{{"type", "Directional"},
                      {"forward", v3(f)},
                      {"rotation", v4(rotationBetween(glm::dvec3(0, 0, 1), f))},
                      {"color", v3(sun.color())},
                      {"intensity", sun.intensity()}};
        }
        default:
            break;
    }
    return makeError(ErrorCode::InvalidArgument,
                     "the " + std::string(shProfileName(p)) + " profile has no form for the sun");
}

bool isShaderPrefix(std::string_view prefix) {
    if (prefix.empty() || prefix.size() > kMaxShaderPrefix) return false;
    const auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
    const auto digit = [](char c) { return c >= '0' && c <= '9'; };
    if (!alpha(prefix[0])) return false;
    for (char c : prefix)
        if (!alpha(c) && !digit(c)) return false;
    // Reserved in GLSL (GLSL ES 3.00 and 4.60 3.7: "gl_" prefixes, "__" anywhere) and HLSL ("__").
    return prefix.substr(0, 3) != "gl_" && prefix.find("__") == std::string_view::npos;
}

Result<std::string> renderShProfile(ShProfile p, const ShCoeffs& radiance, UnityFrame frame,
                                    std::string_view shader_prefix) {
    if ((p == ShProfile::Glsl || p == ShProfile::Hlsl) && !isShaderPrefix(shader_prefix))
        return makeError(ErrorCode::InvalidArgument,
                         "shader prefix '" + std::string(shader_prefix) +
                             "' is not an identifier (a letter or '_', then letters, digits and single '_', "
                             "not starting with gl_, at most " +
                             std::to_string(kMaxShaderPrefix) + " characters)");
    if (shProfileIsJson(p)) {
        Result<nlohmann::ordered_json> d = shProfileData(p, radiance, frame);
        if (!d) return d.error();
        return d->dump();
    }
    PROBE_TRY(checkProfileInput(p, radiance));
    switch (p) {
        case ShProfile::Filament:
            return filamentText(scaled(radiance, shProfileFactors(p, frame)));
        case ShProfile::Glsl:
            return shaderText(radiance, true, std::string(shader_prefix));
        case ShProfile::Hlsl:
            return shaderText(radiance, false, std::string(shader_prefix));
        default:
            break;
    }
    return makeError(ErrorCode::InvalidArgument, "unknown SH profile");
}

}  // namespace probe
