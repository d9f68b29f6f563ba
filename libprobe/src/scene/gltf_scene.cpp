// SPDX-License-Identifier: Apache-2.0
// glTF 2.0 → world-space triangles, lights and cameras.
//
// tinygltf (Debian's shared build) resolves buffers (external files, data URIs, the GLB BIN
// chunk) and decodes images (stb_image, always to RGBA). Before tinygltf sees the file, the JSON
// is parsed with nlohmann::json and every property this loader reads is type-checked, because
// tinygltf silently ignores optional properties of the wrong type. Every index, accessor and
// buffer view is then bound-checked here; tinygltf's own checks are not relied upon.
// Reference: the glTF 2.0 specification (Khronos, 2021), §3.5 (node hierarchy, TRS), §3.6
// (accessors, sparse, normalized integers), §3.7.2 (primitive modes, strip/fan order), §3.7.3
// (skins), §3.9 (alpha modes); KHR_mesh_quantization; KHR_lights_punctual.
#include <probe/gltf_scene.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

namespace probe {
namespace {

using json = nlohmann::json;

// ---------------------------------------------------------------------------------------------
// JSON type checks

enum class Kind { Uint, Num, Bool, Str, Obj, Arr, NumArr, UintArr, ObjArr, StrArr };

bool kindOk(const json& v, Kind k) {
    auto isUint = [](const json& x) {
        if (x.is_number_unsigned()) return true;
        if (x.is_number_integer()) return x.get<long long>() >= 0;
        return false;
    };
    switch (k) {
        case Kind::Uint:
            return isUint(v);
        case Kind::Num:
            return v.is_number();
        case Kind::Bool:
            return v.is_boolean();
        case Kind::Str:
            return v.is_string();
        case Kind::Obj:
            return v.is_object();
        case Kind::Arr:
            return v.is_array();
        case Kind::NumArr:
            return v.is_array() && std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_number(); });
        case Kind::UintArr:
            return v.is_array() && std::all_of(v.begin(), v.end(), isUint);
        case Kind::ObjArr:
            return v.is_array() && std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_object(); });
        case Kind::StrArr:
            return v.is_array() && std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_string(); });
    }
    return false;
}

const char* kindName(Kind k) {
    switch (k) {
        case Kind::Uint:
            return "a non-negative integer";
        case Kind::Num:
            return "a number";
        case Kind::Bool:
            return "a boolean";
        case Kind::Str:
            return "a string";
        case Kind::Obj:
            return "an object";
        case Kind::Arr:
            return "an array";
        case Kind::NumArr:
            return "an array of numbers";
        case Kind::UintArr:
            return "an array of non-negative integers";
        case Kind::ObjArr:
            return "an array of objects";
        case Kind::StrArr:
            return "an array of strings";
    }
    return "?";
}

struct Check {
    const char* key;
    Kind kind;
    int length = -1;  // exact array length, -1 = any
};

Status checkObject(const json& o, std::initializer_list<Check> checks, const std::string& where,
                   const std::string& path) {
    if (!o.is_object()) return makeError(ErrorCode::InputInvalid, where + " must be an object", path);
    for (const Check& c : checks) {
        auto it = o.find(c.key);
        if (it == o.end()) continue;
        if (!kindOk(*it, c.kind))
            return makeError(ErrorCode::InputInvalid, where + "." + c.key + " must be " + kindName(c.kind), path);
        if (c.length >= 0 && int(it->size()) != c.length)
            return makeError(ErrorCode::InputInvalid,
                             where + "." + c.key + " must have " + std::to_string(c.length) + " elements", path);
    }
    return {};
}

#define PROBE_CAT2(a, b) a##b
#define PROBE_CAT(a, b) PROBE_CAT2(a, b)
#define PROBE_TRY_IMPL(expr, var)     \
    do {                              \
        Status var = (expr);          \
        if (!var) return var.error(); \
    } while (0)
#define PROBE_TRY(expr) PROBE_TRY_IMPL(expr, PROBE_CAT(probe_try_, __COUNTER__))

Status checkGltfJson(const json& j, const std::string& path) {
    PROBE_TRY(checkObject(j,
                          {{"scene", Kind::Uint},
                           {"scenes", Kind::ObjArr},
                           {"nodes", Kind::ObjArr},
                           {"meshes", Kind::ObjArr},
                           {"accessors", Kind::ObjArr},
                           {"bufferViews", Kind::ObjArr},
                           {"buffers", Kind::ObjArr},
                           {"materials", Kind::ObjArr},
                           {"skins", Kind::ObjArr},
                           {"cameras", Kind::ObjArr},
                           {"textures", Kind::ObjArr},
                           {"images", Kind::ObjArr},
                           {"samplers", Kind::ObjArr},
                           {"extensionsRequired", Kind::StrArr},
                           {"extensionsUsed", Kind::StrArr},
                           {"extensions", Kind::Obj},
                           {"asset", Kind::Obj}},
                          "glTF", path));
    auto each = [&](const char* name, const std::function<Status(const json&, const std::string&)>& f) -> Status {
        auto it = j.find(name);
        if (it == j.end()) return {};
        for (std::size_t i = 0; i < it->size(); ++i) {
            Status s = f((*it)[i], std::string(name) + "[" + std::to_string(i) + "]");
            if (!s) return s;
        }
        return {};
    };
    PROBE_TRY(each("scenes", [&](const json& o, const std::string& w) {
        return checkObject(o, {{"nodes", Kind::UintArr}}, w, path);
    }));
    PROBE_TRY(each("nodes", [&](const json& o, const std::string& w) -> Status {
        PROBE_TRY(checkObject(o,
                              {{"children", Kind::UintArr},
                               {"mesh", Kind::Uint},
                               {"skin", Kind::Uint},
                               {"camera", Kind::Uint},
                               {"matrix", Kind::NumArr, 16},
                               {"translation", Kind::NumArr, 3},
                               {"rotation", Kind::NumArr, 4},
                               {"scale", Kind::NumArr, 3},
                               {"weights", Kind::NumArr},
                               {"name", Kind::Str},
                               {"extensions", Kind::Obj}},
                              w, path));
        if (o.contains("extensions") && o["extensions"].contains("KHR_lights_punctual"))
            PROBE_TRY(checkObject(o["extensions"]["KHR_lights_punctual"], {{"light", Kind::Uint}},
                                  w + ".extensions.KHR_lights_punctual", path));
        return {};
    }));
    PROBE_TRY(each("meshes", [&](const json& o, const std::string& w) -> Status {
        PROBE_TRY(checkObject(o, {{"primitives", Kind::ObjArr}, {"weights", Kind::NumArr}}, w, path));
        if (!o.contains("primitives")) return makeError(ErrorCode::InputInvalid, w + ".primitives is missing", path);
        for (std::size_t i = 0; i < o["primitives"].size(); ++i) {
            const json& p = o["primitives"][i];
            std::string pw = w + ".primitives[" + std::to_string(i) + "]";
            PROBE_TRY(checkObject(p,
                                  {{"attributes", Kind::Obj},
                                   {"indices", Kind::Uint},
                                   {"mode", Kind::Uint},
                                   {"material", Kind::Uint},
                                   {"targets", Kind::ObjArr},
                                   {"extensions", Kind::Obj}},
                                  pw, path));
            if (p.contains("attributes"))
                for (auto& [k, v] : p["attributes"].items())
                    if (!kindOk(v, Kind::Uint))
                        return makeError(ErrorCode::InputInvalid,
                                         pw + ".attributes." + k + " must be a non-negative integer", path);
            if (p.contains("targets"))
                for (const json& t : p["targets"])
                    for (auto& [k, v] : t.items())
                        if (!kindOk(v, Kind::Uint))
                            return makeError(ErrorCode::InputInvalid,
                                             pw + ".targets." + k + " must be a non-negative integer", path);
        }
        return {};
    }));
    PROBE_TRY(each("accessors", [&](const json& o, const std::string& w) -> Status {
        PROBE_TRY(checkObject(o,
                              {{"bufferView", Kind::Uint},
                               {"byteOffset", Kind::Uint},
                               {"componentType", Kind::Uint},
                               {"count", Kind::Uint},
                               {"type", Kind::Str},
                               {"normalized", Kind::Bool},
                               {"sparse", Kind::Obj},
                               {"min", Kind::NumArr},
                               {"max", Kind::NumArr}},
                              w, path));
        if (o.contains("sparse")) {
            const json& s = o["sparse"];
            PROBE_TRY(checkObject(s, {{"count", Kind::Uint}, {"indices", Kind::Obj}, {"values", Kind::Obj}},
                                  w + ".sparse", path));
            if (s.contains("indices"))
                PROBE_TRY(
                    checkObject(s["indices"],
                                {{"bufferView", Kind::Uint}, {"byteOffset", Kind::Uint}, {"componentType", Kind::Uint}},
                                w + ".sparse.indices", path));
            if (s.contains("values"))
                PROBE_TRY(checkObject(s["values"], {{"bufferView", Kind::Uint}, {"byteOffset", Kind::Uint}},
                                      w + ".sparse.values", path));
        }
        return {};
    }));
    PROBE_TRY(each("bufferViews", [&](const json& o, const std::string& w) {
        return checkObject(o,
                           {{"buffer", Kind::Uint},
                            {"byteOffset", Kind::Uint},
                            {"byteLength", Kind::Uint},
                            {"byteStride", Kind::Uint},
                            {"target", Kind::Uint}},
                           w, path);
    }));
    PROBE_TRY(each("buffers", [&](const json& o, const std::string& w) {
        return checkObject(o, {{"byteLength", Kind::Uint}, {"uri", Kind::Str}}, w, path);
    }));
    PROBE_TRY(each("materials", [&](const json& o, const std::string& w) -> Status {
        PROBE_TRY(checkObject(o,
                              {{"alphaMode", Kind::Str},
                               {"alphaCutoff", Kind::Num},
                               {"doubleSided", Kind::Bool},
                               {"pbrMetallicRoughness", Kind::Obj}},
                              w, path));
        if (o.contains("pbrMetallicRoughness")) {
            const json& pbr = o["pbrMetallicRoughness"];
            PROBE_TRY(checkObject(pbr, {{"baseColorFactor", Kind::NumArr, 4}, {"baseColorTexture", Kind::Obj}},
                                  w + ".pbrMetallicRoughness", path));
            if (pbr.contains("baseColorTexture"))
                PROBE_TRY(checkObject(pbr["baseColorTexture"], {{"index", Kind::Uint}, {"texCoord", Kind::Uint}},
                                      w + ".pbrMetallicRoughness.baseColorTexture", path));
        }
        return {};
    }));
    PROBE_TRY(each("skins", [&](const json& o, const std::string& w) {
        return checkObject(
            o, {{"joints", Kind::UintArr}, {"inverseBindMatrices", Kind::Uint}, {"skeleton", Kind::Uint}}, w, path);
    }));
    PROBE_TRY(each("cameras", [&](const json& o, const std::string& w) -> Status {
        PROBE_TRY(
            checkObject(o, {{"type", Kind::Str}, {"perspective", Kind::Obj}, {"orthographic", Kind::Obj}}, w, path));
        for (const char* k : {"perspective", "orthographic"})
            if (o.contains(k))
                PROBE_TRY(checkObject(o[k],
                                      {{"yfov", Kind::Num},
                                       {"aspectRatio", Kind::Num},
                                       {"znear", Kind::Num},
                                       {"zfar", Kind::Num},
                                       {"xmag", Kind::Num},
                                       {"ymag", Kind::Num}},
                                      w + "." + k, path));
        return {};
    }));
    PROBE_TRY(each("textures", [&](const json& o, const std::string& w) {
        return checkObject(o, {{"source", Kind::Uint}, {"sampler", Kind::Uint}}, w, path);
    }));
    PROBE_TRY(each("samplers", [&](const json& o, const std::string& w) {
        return checkObject(
            o, {{"magFilter", Kind::Uint}, {"minFilter", Kind::Uint}, {"wrapS", Kind::Uint}, {"wrapT", Kind::Uint}}, w,
            path);
    }));
    PROBE_TRY(each("images", [&](const json& o, const std::string& w) {
        return checkObject(o, {{"uri", Kind::Str}, {"bufferView", Kind::Uint}, {"mimeType", Kind::Str}}, w, path);
    }));
    if (j.contains("extensions") && j["extensions"].contains("KHR_lights_punctual")) {
        const json& e = j["extensions"]["KHR_lights_punctual"];
        PROBE_TRY(checkObject(e, {{"lights", Kind::ObjArr}}, "extensions.KHR_lights_punctual", path));
        if (e.contains("lights"))
            for (std::size_t i = 0; i < e["lights"].size(); ++i) {
                const json& l = e["lights"][i];
                std::string w = "KHR_lights_punctual.lights[" + std::to_string(i) + "]";
                PROBE_TRY(checkObject(l,
                                      {{"type", Kind::Str},
                                       {"color", Kind::NumArr, 3},
                                       {"intensity", Kind::Num},
                                       {"range", Kind::Num},
                                       {"spot", Kind::Obj},
                                       {"name", Kind::Str}},
                                      w, path));
                if (!l.contains("type")) return makeError(ErrorCode::InputInvalid, w + ".type is missing", path);
                std::string t = l["type"];
                if (t != "directional" && t != "point" && t != "spot")
                    return makeError(ErrorCode::InputInvalid, w + ".type '" + t + "' is not directional, point or spot",
                                     path);
                if (l.contains("spot"))
                    PROBE_TRY(checkObject(l["spot"], {{"innerConeAngle", Kind::Num}, {"outerConeAngle", Kind::Num}},
                                          w + ".spot", path));
            }
    }
    return {};
}

// Extracts the JSON text of a .gltf or .glb file.
Result<std::string> gltfJsonText(const std::string& bytes, const std::string& path) {
    if (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
        auto u32 = [&](std::size_t off) {
            std::uint32_t v;
            std::memcpy(&v, bytes.data() + off, 4);
            return v;
        };
        if (bytes.size() < 20) return makeError(ErrorCode::InputUnreadable, "truncated GLB header", path);
        if (u32(4) != 2)
            return makeError(ErrorCode::Unsupported, "GLB version " + std::to_string(u32(4)) + " (only 2 is supported)",
                             path);
        std::uint32_t chunk_len = u32(12);
        if (u32(16) != 0x4E4F534Au) return makeError(ErrorCode::InputUnreadable, "first GLB chunk is not JSON", path);
        if (std::uint64_t(chunk_len) + 20 > bytes.size())
            return makeError(ErrorCode::InputUnreadable, "truncated GLB JSON chunk", path);
        return bytes.substr(20, chunk_len);
    }
    return bytes;
}

// ---------------------------------------------------------------------------------------------
// File access through tinygltf with a record of every file read

struct FsRecord {
    std::vector<std::string> files;
};

bool recordingRead(std::vector<unsigned char>* out, std::string* err, const std::string& filepath, void* user) {
    bool ok = tinygltf::ReadWholeFile(out, err, filepath, nullptr);
    if (ok) static_cast<FsRecord*>(user)->files.push_back(filepath);
    return ok;
}
bool plainExists(const std::string& abs_filename, void*) { return tinygltf::FileExists(abs_filename, nullptr); }
// tinygltf's default expands paths with wordexp (shell syntax); file names are taken literally.
std::string literalPath(const std::string& p, void*) { return p; }
bool noWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "writing is disabled";
    return false;
}

// ---------------------------------------------------------------------------------------------
// Accessors

int componentSize(int ct) {
    switch (ct) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
        default:
            return 0;
    }
}

double readComponent(const unsigned char* p, int ct, bool normalized) {
    switch (ct) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            std::int8_t v;
            std::memcpy(&v, p, 1);
            return normalized ? std::max(v / 127.0, -1.0) : double(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return normalized ? p[0] / 255.0 : double(p[0]);
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            std::int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::max(v / 32767.0, -1.0) : double(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            std::uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? v / 65535.0 : double(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            std::uint32_t v;
            std::memcpy(&v, p, 4);
            return normalized ? v / 4294967295.0 : double(v);
        }
        default: {
            float v;
            std::memcpy(&v, p, 4);
            return double(v);
        }
    }
}

class Loader {
public:
    Loader(const tinygltf::Model& m, const json& j, const std::string& path) : m_model(m), m_json(j), m_path(path) {}

    Error invalid(const std::string& msg) const { return makeError(ErrorCode::InputInvalid, msg, m_path); }

    // A byte range [offset, offset + length) inside buffer view `bv`, bound-checked against its buffer.
    Result<const unsigned char*> viewBytes(int bv, std::size_t offset, std::size_t length,
                                           const std::string& what) const {
        if (bv < 0 || std::size_t(bv) >= m_model.bufferViews.size())
            return invalid(what + ": bufferView " + std::to_string(bv) + " does not exist");
        const tinygltf::BufferView& view = m_model.bufferViews[bv];
        if (view.buffer < 0 || std::size_t(view.buffer) >= m_model.buffers.size())
            return invalid("bufferViews[" + std::to_string(bv) + "]: buffer " + std::to_string(view.buffer) +
                           " does not exist");
        const tinygltf::Buffer& buf = m_model.buffers[view.buffer];
        if (view.byteOffset > buf.data.size() || view.byteLength > buf.data.size() - view.byteOffset)
            return invalid("bufferViews[" + std::to_string(bv) + "] lies past the end of buffer " +
                           std::to_string(view.buffer) + " (" + std::to_string(buf.data.size()) + " bytes)");
        if (offset > view.byteLength || length > view.byteLength - offset)
            return invalid(what + " lies past the end of bufferViews[" + std::to_string(bv) + "]");
        return buf.data.data() + view.byteOffset + offset;
    }

    // Reads accessor `index` as doubles, `components` per element (must match its type).
    // Allowed component types are given by `allowed`; normalized integers are converted.
    Result<std::vector<double>> readAccessor(int index, int components, std::initializer_list<int> allowed,
                                             const std::string& what) const {
        std::string w = what + " (accessor " + std::to_string(index) + ")";
        if (index < 0 || std::size_t(index) >= m_model.accessors.size())
            return invalid(what + ": accessor " + std::to_string(index) + " does not exist");
        const tinygltf::Accessor& a = m_model.accessors[index];
        int nc = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
        if (nc != components)
            return invalid(w + " has " + std::to_string(nc) + " components, expected " + std::to_string(components));
        if (std::find(allowed.begin(), allowed.end(), a.componentType) == allowed.end())
            return invalid(w + " has unsupported componentType " + std::to_string(a.componentType));
        const std::size_t count = a.count;
        const int cs = componentSize(a.componentType);
        const std::size_t elem = std::size_t(cs) * components;
        if (count > (std::size_t(1) << 31)) return invalid(w + ": count " + std::to_string(count) + " is absurd");
        std::vector<double> out(count * components, 0.0);
        if (a.bufferView >= 0 && count > 0) {
            const tinygltf::BufferView* view =
                std::size_t(a.bufferView) < m_model.bufferViews.size() ? &m_model.bufferViews[a.bufferView] : nullptr;
            std::size_t stride = view && view->byteStride ? view->byteStride : elem;
            if (stride < elem)
                return invalid(w + ": byteStride " + std::to_string(stride) + " is smaller than the element");
            auto bytes = viewBytes(a.bufferView, a.byteOffset, (count - 1) * stride + elem, w);
            if (!bytes) return bytes.error();
            const unsigned char* base = *bytes;
            for (std::size_t i = 0; i < count; ++i)
                for (int c = 0; c < components; ++c)
                    out[i * components + c] =
                        readComponent(base + i * stride + std::size_t(c) * cs, a.componentType, a.normalized);
        }
        if (a.sparse.isSparse) {
            const auto& s = a.sparse;
            if (s.count < 0 || std::size_t(s.count) > count)
                return invalid(w + ": sparse count exceeds the accessor count");
            int ics = componentSize(s.indices.componentType);
            if (s.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
                s.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT ||
                s.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT || ics == 0)
                return invalid(w + ": sparse indices must be unsigned integers");
            auto ib = viewBytes(s.indices.bufferView, std::size_t(s.indices.byteOffset), std::size_t(s.count) * ics,
                                w + " sparse indices");
            if (!ib) return ib.error();
            auto vb = viewBytes(s.values.bufferView, std::size_t(s.values.byteOffset), std::size_t(s.count) * elem,
                                w + " sparse values");
            if (!vb) return vb.error();
            for (int k = 0; k < s.count; ++k) {
                double di = readComponent(*ib + std::size_t(k) * ics, s.indices.componentType, false);
                std::size_t idx = std::size_t(di);
                if (idx >= count) return invalid(w + ": sparse index " + std::to_string(idx) + " is out of range");
                for (int c = 0; c < components; ++c)
                    out[idx * components + c] =
                        readComponent(*vb + std::size_t(k) * elem + std::size_t(c) * cs, a.componentType, a.normalized);
            }
        }
        return out;
    }

    const tinygltf::Model& m_model;
    const json& m_json;
    std::string m_path;
};

bool finite(const glm::dmat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) return false;
    return true;
}

glm::dmat4 localMatrix(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) return glm::make_mat4(n.matrix.data());
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (n.translation.size() == 3)
        t = glm::translate(glm::dmat4(1.0), glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    if (n.rotation.size() == 4) {
        glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
        double len = glm::length(q);
        if (len > 0) q = q / len;
        r = glm::mat4_cast(q);
    }
    if (n.scale.size() == 3) s = glm::scale(glm::dmat4(1.0), glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    return t * r * s;
}

}  // namespace

double sampleAlpha(const AlphaTexture& t, double u, double v) {
    if (t.width <= 0 || t.height <= 0) return 1.0;
    auto wrap = [](long long i, int n, int mode) -> int {
        if (mode == 33071) return int(std::clamp<long long>(i, 0, n - 1));
        if (mode == 33648) {
            long long period = 2LL * n;
            long long k = ((i % period) + period) % period;
            return int(k < n ? k : period - 1 - k);
        }
        return int(((i % n) + n) % n);
    };
    if (!std::isfinite(u) || !std::isfinite(v)) return 1.0;
    // texel centres at (i + 0.5)/W: the GL convention glTF follows
    double x = u * t.width - 0.5, y = v * t.height - 0.5;
    if (t.nearest) {
        long long i = (long long)std::floor(x + 0.5), j = (long long)std::floor(y + 0.5);
        return t.alpha[std::size_t(wrap(j, t.height, t.wrap_t)) * t.width + wrap(i, t.width, t.wrap_s)];
    }
    double fx = std::floor(x), fy = std::floor(y);
    long long i0 = (long long)fx, j0 = (long long)fy;
    double ax = x - fx, ay = y - fy;
    auto at = [&](long long i, long long j) {
        return double(t.alpha[std::size_t(wrap(j, t.height, t.wrap_t)) * t.width + wrap(i, t.width, t.wrap_s)]);
    };
    return (1 - ay) * ((1 - ax) * at(i0, j0) + ax * at(i0 + 1, j0)) +
           ay * ((1 - ax) * at(i0, j0 + 1) + ax * at(i0 + 1, j0 + 1));
}

bool alphaCovers(const Scene& scene, std::size_t tri, double b0, double b1, double b2) {
    const SceneTriangle& t = scene.triangles[tri];
    const SceneMaterial& m = scene.materials[t.material];
    if (m.alpha_mode != AlphaMode::Mask) return true;
    double a = m.base_alpha;
    if (m.texture >= 0 && t.uv >= 0) {
        const auto& uv = scene.uvs[std::size_t(t.uv)];
        glm::dvec2 p = b0 * uv[0] + b1 * uv[1] + b2 * uv[2];
        a *= sampleAlpha(scene.textures[std::size_t(m.texture)], p.x, p.y);
    }
    return a >= m.alpha_cutoff;
}

Result<Scene> loadGltfScene(const std::string& path, const GltfLoadOptions& options) {
    // 1. raw bytes, JSON type checks, required extensions
    std::ifstream f(path, std::ios::binary);
    if (!f) return makeError(ErrorCode::InputUnreadable, "cannot open the glTF file (check the path)", path);
    std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (bytes.empty()) return makeError(ErrorCode::InputUnreadable, "the file is empty", path);
    auto text = gltfJsonText(bytes, path);
    if (!text) return text.error();
    json j = json::parse(*text, nullptr, false);
    if (j.is_discarded() || !j.is_object())
        return makeError(ErrorCode::InputUnreadable, "not a glTF file (the JSON does not parse)", path);
    PROBE_TRY(checkGltfJson(j, path));
    Scene scene;
    scene.path = path;
    if (j.contains("extensionsRequired")) {
        for (const auto& e : j["extensionsRequired"]) {
            std::string name = e.get<std::string>();
            if (name == "KHR_draco_mesh_compression" || name == "EXT_meshopt_compression" ||
                name == "KHR_meshopt_compression" || name == "EXT_mesh_gpu_instancing")
                return makeError(ErrorCode::Unsupported,
                                 "requires the extension " + name +
                                     ", which shadowbake does not support (decompress the file first, e.g. gltfpack or "
                                     "gltf-transform)",
                                 path);
            static const std::set<std::string> kKnown = {
                "KHR_lights_punctual", "KHR_mesh_quantization", "KHR_texture_transform",          "KHR_materials_unlit",
                "KHR_texture_basisu",  "EXT_texture_webp",      "KHR_materials_emissive_strength"};
            if (!kKnown.count(name) && name.rfind("KHR_materials_", 0) != 0)
                scene.notes.push_back("required extension " + name + " is not known; geometry is read as plain glTF");
        }
    }

    // 2. tinygltf: buffers and images
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    FsRecord record;
    loader.SetFsCallbacks(tinygltf::FsCallbacks{&plainExists, &literalPath, &recordingRead, &noWrite, &record});
    std::string err, warn;
    bool ok = false;
    try {
        bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
        std::string base_dir = path.find('/') == std::string::npos ? std::string(".") : path.substr(0, path.rfind('/'));
        if (glb)
            ok = loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                             unsigned(bytes.size()), base_dir);
        else
            ok = loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), base_dir);
    } catch (const std::exception& e) {
        err = e.what();
        ok = false;
    }
    if (!ok) {
        std::string msg = err.empty() ? warn : err;
        for (char& c : msg)
            if (c == '\n' || c == '\r') c = ' ';
        while (!msg.empty() && msg.back() == ' ') msg.pop_back();
        return makeError(ErrorCode::InputUnreadable, "tinygltf: " + msg, path);
    }
    scene.files_read.push_back(path);
    for (const std::string& p : record.files)
        if (std::find(scene.files_read.begin(), scene.files_read.end(), p) == scene.files_read.end())
            scene.files_read.push_back(p);

    Loader L(model, j, path);
    const std::size_t node_count = model.nodes.size();

    // 3. node graph: parents, cycles, world matrices
    std::vector<int> parent(node_count, -1);
    for (std::size_t i = 0; i < node_count; ++i)
        for (int c : model.nodes[i].children) {
            if (c < 0 || std::size_t(c) >= node_count)
                return L.invalid("nodes[" + std::to_string(i) + "].children: node " + std::to_string(c) +
                                 " does not exist");
            if (std::size_t(c) == i) return L.invalid("node cycle: nodes[" + std::to_string(i) + "] is its own child");
            if (parent[c] >= 0)
                return L.invalid("nodes[" + std::to_string(c) + "] has two parents (" + std::to_string(parent[c]) +
                                 " and " + std::to_string(i) + "); the node graph must be a forest");
            parent[c] = int(i);
        }
    std::vector<glm::dmat4> world(node_count);
    std::vector<int> state(node_count, 0);  // 0 new, 1 in progress, 2 done
    for (std::size_t i = 0; i < node_count; ++i) {
        // walk up to a done node or a root, detecting cycles
        std::vector<int> chain;
        int n = int(i);
        while (n >= 0 && state[n] != 2) {
            if (state[n] == 1) return L.invalid("node cycle through nodes[" + std::to_string(n) + "]");
            state[n] = 1;
            chain.push_back(n);
            n = parent[n];
        }
        for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
            int c = *it;
            glm::dmat4 local = localMatrix(model.nodes[c]);
            if (!finite(local)) return L.invalid("nodes[" + std::to_string(c) + "] has a non-finite transform");
            world[c] = parent[c] >= 0 ? world[parent[c]] * local : local;
            state[c] = 2;
        }
    }

    // 4. the scene's nodes
    if (model.scenes.empty()) return L.invalid("the file has no scenes (nothing to render)");
    int scene_index = options.scene >= 0 ? options.scene : (model.defaultScene >= 0 ? model.defaultScene : 0);
    if (std::size_t(scene_index) >= model.scenes.size())
        return makeError(ErrorCode::InvalidArgument,
                         "scene " + std::to_string(scene_index) + " does not exist (the file has " +
                             std::to_string(model.scenes.size()) + "; use --scene 0.." +
                             std::to_string(model.scenes.size() - 1) + ")",
                         path);
    std::vector<int> instanced;
    {
        std::vector<int> stack;
        for (int r : model.scenes[scene_index].nodes) {
            if (r < 0 || std::size_t(r) >= node_count)
                return L.invalid("scenes[" + std::to_string(scene_index) + "].nodes: node " + std::to_string(r) +
                                 " does not exist");
        }
        const auto& roots = model.scenes[scene_index].nodes;
        for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back(*it);
        std::vector<char> seen(node_count, 0);
        while (!stack.empty()) {
            int n = stack.back();
            stack.pop_back();
            if (seen[n]) return L.invalid("nodes[" + std::to_string(n) + "] is reached twice from the scene");
            seen[n] = 1;
            instanced.push_back(n);
            const auto& ch = model.nodes[n].children;
            for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(*it);
        }
    }

    // 5. materials (index 0 = default material; glTF material k is k + 1)
    scene.materials.push_back(SceneMaterial{});
    std::map<int, int> texture_slot;
    std::map<int, int> color_slot;  // glTF texture -> Scene::color_textures (-1: not decoded)
    for (std::size_t mi = 0; mi < model.materials.size(); ++mi) {
        const tinygltf::Material& gm = model.materials[mi];
        const json& jm = j["materials"][mi];
        SceneMaterial sm;
        std::string mode = jm.value("alphaMode", std::string("OPAQUE"));
        if (mode == "MASK")
            sm.alpha_mode = AlphaMode::Mask;
        else if (mode == "BLEND")
            sm.alpha_mode = AlphaMode::Blend;
        else if (mode != "OPAQUE")
            return L.invalid("materials[" + std::to_string(mi) + "].alphaMode '" + mode +
                             "' is not OPAQUE, MASK or BLEND");
        sm.alpha_cutoff = jm.value("alphaCutoff", 0.5);
        sm.double_sided = jm.value("doubleSided", false);
        if (gm.pbrMetallicRoughness.baseColorFactor.size() == 4)
            sm.base_alpha = gm.pbrMetallicRoughness.baseColorFactor[3];
        if (gm.pbrMetallicRoughness.baseColorFactor.size() == 4)
            sm.base_color =
                glm::dvec4(gm.pbrMetallicRoughness.baseColorFactor[0], gm.pbrMetallicRoughness.baseColorFactor[1],
                           gm.pbrMetallicRoughness.baseColorFactor[2], gm.pbrMetallicRoughness.baseColorFactor[3]);
        int tex = gm.pbrMetallicRoughness.baseColorTexture.index;
        sm.tex_coord = std::max(0, gm.pbrMetallicRoughness.baseColorTexture.texCoord);
        if (tex >= 0) {
            // The base-colour image for renderers (every alpha mode). Bad references and
            // undecoded images only leave color_texture = -1 here: shadow geometry does not
            // depend on them (the MASK path below reports them as errors, as before).
            auto found = color_slot.find(tex);
            if (found != color_slot.end()) {
                sm.color_texture = found->second;
            } else if (std::size_t(tex) < model.textures.size()) {
                const tinygltf::Texture& gt = model.textures[tex];
                const bool refs_ok = gt.source >= 0 && std::size_t(gt.source) < model.images.size() &&
                                     (gt.sampler < 0 || std::size_t(gt.sampler) < model.samplers.size());
                const tinygltf::Image empty_image;
                const tinygltf::Image& img = refs_ok ? model.images[gt.source] : empty_image;
                const int bpc = img.bits == 16 ? 2 : 1;
                const bool decoded = refs_ok && !img.image.empty() && img.width > 0 && img.height > 0 &&
                                     img.component >= 1 && img.component <= 4 &&
                                     img.image.size() >= std::size_t(img.width) * img.height * img.component * bpc;
                int slot = -1;
                if (decoded) {
                    ColorTexture ct;
                    ct.width = img.width;
                    ct.height = img.height;
                    const std::size_t count = std::size_t(img.width) * img.height;
                    ct.rgba.resize(count * 4);
                    const int nc = img.component;
                    for (std::size_t p = 0; p < count; ++p) {
                        auto ch = [&](int c) {  // high byte of 16-bit samples (little-endian)
                            return img.image[(p * nc + std::size_t(c)) * bpc + std::size_t(bpc - 1)];
                        };
                        std::uint8_t* o = &ct.rgba[p * 4];
                        if (nc <= 2) {
                            o[0] = o[1] = o[2] = ch(0);
                            o[3] = nc == 2 ? ch(1) : 255;
                        } else {
                            o[0] = ch(0);
                            o[1] = ch(1);
                            o[2] = ch(2);
                            o[3] = nc == 4 ? ch(3) : 255;
                        }
                    }
                    if (gt.sampler >= 0) {
                        const tinygltf::Sampler& s = model.samplers[gt.sampler];
                        ct.wrap_s = s.wrapS;
                        ct.wrap_t = s.wrapT;
                        ct.mag_filter = s.magFilter;
                        ct.min_filter = s.minFilter;
                    }
                    slot = int(scene.color_textures.size());
                    scene.color_textures.push_back(std::move(ct));
                }
                color_slot[tex] = slot;
                sm.color_texture = slot;
            }
        }
        if (sm.alpha_mode == AlphaMode::Mask && tex >= 0) {
            if (std::size_t(tex) >= model.textures.size())
                return L.invalid("materials[" + std::to_string(mi) + "]: texture " + std::to_string(tex) +
                                 " does not exist");
            auto found = texture_slot.find(tex);
            if (found != texture_slot.end()) {
                sm.texture = found->second;
            } else {
                const tinygltf::Texture& gt = model.textures[tex];
                if (gt.source < 0 || std::size_t(gt.source) >= model.images.size())
                    return L.invalid("textures[" + std::to_string(tex) + "]: image " + std::to_string(gt.source) +
                                     " does not exist");
                const tinygltf::Image& img = model.images[gt.source];
                if (img.image.empty() || img.width <= 0 || img.height <= 0 || img.component <= 0)
                    return makeError(ErrorCode::InputUnreadable,
                                     "images[" + std::to_string(gt.source) + "] (the alpha mask of materials[" +
                                         std::to_string(mi) + "]) could not be loaded or decoded",
                                     path);
                AlphaTexture at;
                at.width = img.width;
                at.height = img.height;
                at.alpha.resize(std::size_t(img.width) * img.height, 1.0f);
                int bpc = img.bits == 16 ? 2 : 1;
                if (img.image.size() < std::size_t(img.width) * img.height * img.component * bpc)
                    return L.invalid("images[" + std::to_string(gt.source) + "] decoded to fewer bytes than its size");
                if (img.component == 4 || img.component == 2) {
                    int ac = img.component - 1;
                    for (std::size_t p = 0; p < at.alpha.size(); ++p) {
                        const unsigned char* px = img.image.data() + (p * img.component + ac) * bpc;
                        at.alpha[p] = bpc == 2 ? float((px[0] | (px[1] << 8)) / 65535.0) : float(px[0] / 255.0);
                    }
                }
                if (gt.sampler >= 0) {
                    if (std::size_t(gt.sampler) >= model.samplers.size())
                        return L.invalid("textures[" + std::to_string(tex) + "]: sampler " +
                                         std::to_string(gt.sampler) + " does not exist");
                    const tinygltf::Sampler& s = model.samplers[gt.sampler];
                    at.wrap_s = s.wrapS;
                    at.wrap_t = s.wrapT;
                    at.nearest = s.magFilter == 9728;
                }
                sm.texture = int(scene.textures.size());
                texture_slot[tex] = sm.texture;
                scene.textures.push_back(std::move(at));
            }
        }
        scene.materials.push_back(sm);
    }

    // 6. meshes
    for (int n : instanced) {
        const tinygltf::Node& node = model.nodes[n];
        const json& jn = j["nodes"][n];
        // lights and cameras
        if (jn.contains("extensions") && jn["extensions"].contains("KHR_lights_punctual") &&
            jn["extensions"]["KHR_lights_punctual"].contains("light")) {
            std::size_t li = jn["extensions"]["KHR_lights_punctual"]["light"].get<std::size_t>();
            const json* lights = nullptr;
            if (j.contains("extensions") && j["extensions"].contains("KHR_lights_punctual") &&
                j["extensions"]["KHR_lights_punctual"].contains("lights"))
                lights = &j["extensions"]["KHR_lights_punctual"]["lights"];
            if (!lights || li >= lights->size())
                return L.invalid("nodes[" + std::to_string(n) + "]: KHR_lights_punctual light " + std::to_string(li) +
                                 " does not exist");
            const json& jl = (*lights)[li];
            SceneLight sl;
            sl.name = jl.value("name", std::string());
            sl.light_index = int(li);
            sl.node = n;
            sl.type = jl["type"].get<std::string>();
            if (jl.contains("color"))
                sl.color = glm::dvec3(jl["color"][0].get<double>(), jl["color"][1].get<double>(),
                                      jl["color"][2].get<double>());
            sl.intensity = jl.value("intensity", 1.0);
            sl.range = jl.value("range", 0.0);
            if (jl.contains("spot")) {
                sl.inner_cone = jl["spot"].value("innerConeAngle", 0.0);
                sl.outer_cone = jl["spot"].value("outerConeAngle", 0.7853981633974483);
            }
            if (sl.type == "spot" && !(sl.outer_cone > 0.0 && sl.outer_cone <= 1.5707963267948966))
                return L.invalid("KHR_lights_punctual.lights[" + std::to_string(li) +
                                 "].spot.outerConeAngle must be in (0, pi/2]");
            sl.world = world[n];
            scene.lights.push_back(sl);
        }
        if (node.camera >= 0) {
            if (std::size_t(node.camera) >= model.cameras.size())
                return L.invalid("nodes[" + std::to_string(n) + "]: camera " + std::to_string(node.camera) +
                                 " does not exist");
            const json& jc = j["cameras"][node.camera];
            SceneCamera sc;
            sc.name = jc.value("name", std::string());
            sc.camera_index = node.camera;
            sc.node = n;
            sc.perspective = jc.value("type", std::string("perspective")) != "orthographic";
            if (sc.perspective && jc.contains("perspective")) {
                const json& p = jc["perspective"];
                sc.yfov = p.value("yfov", 0.8);
                sc.aspect = p.value("aspectRatio", 0.0);
                sc.znear = p.value("znear", 0.1);
                sc.zfar = p.value("zfar", 0.0);
            } else if (!sc.perspective && jc.contains("orthographic")) {
                const json& o = jc["orthographic"];
                sc.xmag = o.value("xmag", 1.0);
                sc.ymag = o.value("ymag", 1.0);
                sc.znear = o.value("znear", 0.0);
                sc.zfar = o.value("zfar", 0.0);
            }
            sc.world = world[n];
            scene.cameras.push_back(sc);
        }
        if (node.mesh < 0) continue;
        if (std::size_t(node.mesh) >= model.meshes.size())
            return L.invalid("nodes[" + std::to_string(n) + "]: mesh " + std::to_string(node.mesh) + " does not exist");
        const tinygltf::Mesh& mesh = model.meshes[node.mesh];
        std::string mw = "meshes[" + std::to_string(node.mesh) + "]";

        // skin joint matrices
        std::vector<glm::dmat4> joint_mats;
        if (node.skin >= 0) {
            if (std::size_t(node.skin) >= model.skins.size())
                return L.invalid("nodes[" + std::to_string(n) + "]: skin " + std::to_string(node.skin) +
                                 " does not exist");
            const tinygltf::Skin& skin = model.skins[node.skin];
            std::vector<double> ibm;
            if (skin.inverseBindMatrices >= 0) {
                auto r = L.readAccessor(skin.inverseBindMatrices, 16, {TINYGLTF_COMPONENT_TYPE_FLOAT},
                                        "skins[" + std::to_string(node.skin) + "].inverseBindMatrices");
                if (!r) return r.error();
                ibm = std::move(*r);
                if (ibm.size() < skin.joints.size() * 16)
                    return L.invalid("skins[" + std::to_string(node.skin) + "]: fewer inverseBindMatrices than joints");
            }
            for (std::size_t k = 0; k < skin.joints.size(); ++k) {
                int jn_ = skin.joints[k];
                if (jn_ < 0 || std::size_t(jn_) >= node_count)
                    return L.invalid("skins[" + std::to_string(node.skin) + "].joints: node " + std::to_string(jn_) +
                                     " does not exist");
                glm::dmat4 inv = ibm.empty() ? glm::dmat4(1.0) : glm::make_mat4(ibm.data() + 16 * k);
                joint_mats.push_back(world[jn_] * inv);
            }
        }

        for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const tinygltf::Primitive& prim = mesh.primitives[pi];
            std::string pw = mw + ".primitives[" + std::to_string(pi) + "]";
            int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
            if (mode <= TINYGLTF_MODE_LINE_STRIP) {
                scene.notes.push_back(pw + ": " + (mode == 0 ? "POINTS" : "LINES") +
                                      " primitive skipped (casts no shadow)");
                continue;
            }
            if (mode > TINYGLTF_MODE_TRIANGLE_FAN)
                return L.invalid(pw + ".mode " + std::to_string(mode) + " is not a glTF primitive mode");
            auto pos_it = prim.attributes.find("POSITION");
            if (pos_it == prim.attributes.end()) {
                scene.notes.push_back(pw + ": no POSITION attribute, skipped");
                continue;
            }
            const std::initializer_list<int> kPosTypes = {
                TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
            auto pos = L.readAccessor(pos_it->second, 3, kPosTypes, pw + " POSITION");
            if (!pos) return pos.error();
            std::vector<double>& P = *pos;
            const std::size_t vcount = P.size() / 3;
            // morph targets
            if (!prim.targets.empty()) {
                std::vector<double> weights(prim.targets.size(), 0.0);
                const std::vector<double>& src = !node.weights.empty() ? node.weights : mesh.weights;
                for (std::size_t t = 0; t < weights.size() && t < src.size(); ++t) weights[t] = src[t];
                for (std::size_t t = 0; t < prim.targets.size(); ++t) {
                    if (weights[t] == 0.0) continue;
                    auto ti = prim.targets[t].find("POSITION");
                    if (ti == prim.targets[t].end()) continue;
                    auto d = L.readAccessor(ti->second, 3, kPosTypes,
                                            pw + " morph target " + std::to_string(t) + " POSITION");
                    if (!d) return d.error();
                    if (d->size() != P.size())
                        return L.invalid(pw + ": morph target " + std::to_string(t) + " has a different vertex count");
                    for (std::size_t k = 0; k < P.size(); ++k) P[k] += weights[t] * (*d)[k];
                }
            }
            // per-vertex world matrices: skin or the node's world matrix
            std::vector<glm::dmat4> vmat;
            bool use_skin = false;
            if (node.skin >= 0 && prim.attributes.count("JOINTS_0") && prim.attributes.count("WEIGHTS_0")) {
                use_skin = true;
                vmat.assign(vcount, glm::dmat4(0.0));
                for (int set = 0;; ++set) {
                    auto ji = prim.attributes.find("JOINTS_" + std::to_string(set));
                    auto wi = prim.attributes.find("WEIGHTS_" + std::to_string(set));
                    if (ji == prim.attributes.end() || wi == prim.attributes.end()) break;
                    auto J = L.readAccessor(
                        ji->second, 4, {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                        pw + " JOINTS_" + std::to_string(set));
                    if (!J) return J.error();
                    auto W = L.readAccessor(wi->second, 4,
                                            {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                                            pw + " WEIGHTS_" + std::to_string(set));
                    if (!W) return W.error();
                    if (J->size() != vcount * 4 || W->size() != vcount * 4)
                        return L.invalid(pw + ": JOINTS/WEIGHTS count differs from POSITION");
                    for (std::size_t v = 0; v < vcount; ++v)
                        for (int c = 0; c < 4; ++c) {
                            double w = (*W)[v * 4 + c];
                            if (w == 0.0) continue;
                            std::size_t jj = std::size_t((*J)[v * 4 + c]);
                            if (jj >= joint_mats.size())
                                return L.invalid(pw + ": joint index " + std::to_string(jj) + " is out of range");
                            vmat[v] += w * joint_mats[jj];
                        }
                }
            }
            // world positions
            std::vector<glm::dvec3> wp(vcount);
            for (std::size_t v = 0; v < vcount; ++v) {
                glm::dvec4 p(P[3 * v], P[3 * v + 1], P[3 * v + 2], 1.0);
                glm::dvec4 q = (use_skin ? vmat[v] : world[n]) * p;
                if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
                    return makeError(ErrorCode::InputInvalid,
                                     pw + ": vertex " + std::to_string(v) + " has a NaN/Inf position", path);
                wp[v] = glm::dvec3(q);
            }
            // indices
            std::vector<std::uint32_t> idx;
            if (prim.indices >= 0) {
                auto I = L.readAccessor(prim.indices, 1,
                                        {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                         TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
                                        pw + " indices");
                if (!I) return I.error();
                idx.resize(I->size());
                for (std::size_t k = 0; k < I->size(); ++k) {
                    double v = (*I)[k];
                    if (v >= double(vcount))
                        return L.invalid(pw + ": index " + std::to_string(std::uint64_t(v)) + " at position " +
                                         std::to_string(k) + " is out of range (" + std::to_string(vcount) +
                                         " vertices)");
                    idx[k] = std::uint32_t(v);
                }
            } else {
                idx.resize(vcount);
                for (std::size_t k = 0; k < vcount; ++k) idx[k] = std::uint32_t(k);
            }
            // material and texture coordinates
            std::uint32_t mat = 0;
            if (prim.material >= 0) {
                if (std::size_t(prim.material) >= model.materials.size())
                    return L.invalid(pw + ": material " + std::to_string(prim.material) + " does not exist");
                mat = std::uint32_t(prim.material + 1);
            }
            const SceneMaterial& sm = scene.materials[mat];
            if (sm.alpha_mode == AlphaMode::Blend && options.skip_blend) continue;
            if (sm.alpha_mode == AlphaMode::Mask && sm.texture < 0 && sm.base_alpha < sm.alpha_cutoff)
                continue;  // never covers
            std::vector<double> uv;
            const bool mask_uv = sm.alpha_mode == AlphaMode::Mask && sm.texture >= 0;
            if (prim.material >= 0 && model.materials[prim.material].pbrMetallicRoughness.baseColorTexture.index >= 0) {
                int tc = model.materials[prim.material].pbrMetallicRoughness.baseColorTexture.texCoord;
                auto ui = prim.attributes.find("TEXCOORD_" + std::to_string(tc));
                if (ui != prim.attributes.end()) {
                    auto U = L.readAccessor(ui->second, 2,
                                            {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                             TINYGLTF_COMPONENT_TYPE_SHORT},
                                            pw + " TEXCOORD_" + std::to_string(tc));
                    // MASK coordinates decide coverage: errors as before. For other materials they
                    // only colour a render, and a bad accessor must not change the shadow geometry:
                    // it is dropped.
                    if (!U) {
                        if (mask_uv) return U.error();
                    } else if (U->size() != vcount * 2) {
                        if (mask_uv) return L.invalid(pw + ": TEXCOORD count differs from POSITION");
                    } else {
                        uv = std::move(*U);
                    }
                }
            }
            // vertex normals (world space, inverse transpose of the vertex's world matrix); like
            // non-MASK texture coordinates, an unreadable NORMAL is dropped, never an error.
            std::vector<glm::dvec3> wn;
            if (auto ni_ = prim.attributes.find("NORMAL"); ni_ != prim.attributes.end()) {
                const std::initializer_list<int> kNormalTypes = {
                    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT};
                auto N = L.readAccessor(ni_->second, 3, kNormalTypes, pw + " NORMAL");
                if (N && N->size() == vcount * 3) {
                    std::vector<double>& NV = *N;
                    bool ok_targets = true;
                    if (!prim.targets.empty()) {
                        const std::vector<double>& src = !node.weights.empty() ? node.weights : mesh.weights;
                        for (std::size_t t = 0; t < prim.targets.size() && t < src.size(); ++t) {
                            if (src[t] == 0.0) continue;
                            auto ti = prim.targets[t].find("NORMAL");
                            if (ti == prim.targets[t].end()) continue;
                            auto d = L.readAccessor(ti->second, 3, kNormalTypes, pw + " morph target NORMAL");
                            if (!d || d->size() != NV.size()) {
                                ok_targets = false;
                                break;
                            }
                            for (std::size_t k = 0; k < NV.size(); ++k) NV[k] += src[t] * (*d)[k];
                        }
                    }
                    if (ok_targets) {
                        wn.resize(vcount);
                        const glm::dmat3 node_it = glm::transpose(glm::inverse(glm::dmat3(world[n])));
                        for (std::size_t v = 0; v < vcount; ++v) {
                            glm::dvec3 nv(NV[3 * v], NV[3 * v + 1], NV[3 * v + 2]);
                            glm::dmat3 it = use_skin ? glm::transpose(glm::inverse(glm::dmat3(vmat[v]))) : node_it;
                            glm::dvec3 q = it * nv;
                            double len = glm::length(q);
                            // zero / non-finite: replaced by the face normal at emit time
                            wn[v] = (std::isfinite(len) && len > 0.0) ? q / len : glm::dvec3(0.0);
                        }
                    }
                }
            }
            // assemble triangles (glTF 2.0 §3.7.2.1 orders for strips and fans)
            auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
                SceneTriangle t;
                t.p[0] = wp[a];
                t.p[1] = wp[b];
                t.p[2] = wp[c];
                t.material = mat;
                double det = glm::determinant(glm::dmat3(use_skin ? vmat[a] : world[n]));
                std::array<glm::dvec2, 3> tuv{};
                if (!uv.empty())
                    tuv = {glm::dvec2(uv[2 * a], uv[2 * a + 1]), glm::dvec2(uv[2 * b], uv[2 * b + 1]),
                           glm::dvec2(uv[2 * c], uv[2 * c + 1])};
                std::array<glm::dvec3, 3> tn{};
                if (!wn.empty()) tn = {wn[a], wn[b], wn[c]};
                if (det < 0) {
                    std::swap(t.p[1], t.p[2]);
                    std::swap(tuv[1], tuv[2]);
                    std::swap(tn[1], tn[2]);
                }
                if (!uv.empty()) {
                    t.uv = std::int32_t(scene.uvs.size());
                    scene.uvs.push_back(tuv);
                }
                if (!wn.empty()) {
                    glm::dvec3 fn = glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
                    double fl = glm::length(fn);
                    fn = fl > 0.0 ? fn / fl : glm::dvec3(0.0, 1.0, 0.0);
                    for (glm::dvec3& v : tn)
                        if (v == glm::dvec3(0.0)) v = fn;
                    t.n = std::int32_t(scene.normals.size());
                    scene.normals.push_back(tn);
                }
                scene.triangles.push_back(t);
            };
            const std::size_t ni = idx.size();
            if (mode == TINYGLTF_MODE_TRIANGLES) {
                for (std::size_t k = 0; k + 2 < ni; k += 3) emit(idx[k], idx[k + 1], idx[k + 2]);
            } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                for (std::size_t k = 0; k + 2 < ni; ++k) {
                    if (k % 2 == 0)
                        emit(idx[k], idx[k + 1], idx[k + 2]);
                    else
                        emit(idx[k + 1], idx[k], idx[k + 2]);
                }
            } else {
                for (std::size_t k = 1; k + 1 < ni; ++k) emit(idx[k], idx[k + 1], idx[0]);
            }
        }
    }
    if (scene.triangles.empty())
        return makeError(ErrorCode::InputInvalid, "the scene has no triangles (nothing casts a shadow)", path);
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const SceneTriangle& t : scene.triangles)
        for (const glm::dvec3& p : t.p) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    scene.bounds_min = lo;
    scene.bounds_max = hi;
    return scene;
}

}  // namespace probe
