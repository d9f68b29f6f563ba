// SPDX-License-Identifier: Apache-2.0
// The glTF 2.0 property table and its checker (docs/shadowbake.md#scene). tinygltf ignores
// optional properties of the wrong type and stores indices in `int`, so every property of the
// core schema (and KHR_lights_punctual) is checked here first: JSON type, array length,
// enumerated values, required properties, and for an index the array it points into.
// Extension objects other than KHR_lights_punctual are only checked to be objects, `extras`
// not at all.
#include "scene/gltf_schema.h"

#include <algorithm>
#include <initializer_list>
#include <vector>

namespace probe::gltf {
namespace {

using json = nlohmann::json;

enum class Kind { Any, Uint, Num, Bool, Str, Obj, NumArr, UintArr, ObjArr, StrArr, UintMap };

struct Shape;

// One property of an object. `ref` is the dotted path from the document root of the array an
// index points into ("meshes", "extensions.KHR_lights_punctual.lights"); `shape` the shape of
// an object (or of every element of an array of objects).
struct Prop {
    const char* key;
    Kind kind;
    const Shape* shape = nullptr;
    const char* ref = nullptr;
    int length = -1;  // exact array length, -1 = any
    bool required = false;
    std::vector<long long> ints = {};       // allowed integer values (empty: any)
    std::vector<std::string> strings = {};  // allowed string values (empty: any)
    long long max = (1LL << 53);            // largest integer accepted
};

struct Shape {
    std::vector<Prop> props;
};

constexpr long long kInt32Max = 2147483647;

Prop uintProp(const char* key, const char* ref = nullptr, bool required = false) {
    return Prop{key, Kind::Uint, nullptr, ref, -1, required};
}
Prop intEnum(const char* key, std::vector<long long> values, bool required = false) {
    Prop p{key, Kind::Uint, nullptr, nullptr, -1, required};
    p.ints = std::move(values);
    return p;
}
Prop strEnum(const char* key, std::vector<std::string> values, bool required = false) {
    Prop p{key, Kind::Str, nullptr, nullptr, -1, required};
    p.strings = std::move(values);
    return p;
}
Prop numProp(const char* key) { return Prop{key, Kind::Num}; }
Prop numArr(const char* key, int length = -1) { return Prop{key, Kind::NumArr, nullptr, nullptr, length}; }
Prop strProp(const char* key, bool required = false) { return Prop{key, Kind::Str, nullptr, nullptr, -1, required}; }
Prop object(const char* key, const Shape& s, bool required = false) {
    return Prop{key, Kind::Obj, &s, nullptr, -1, required};
}
Prop objects(const char* key, const Shape& s, bool required = false) {
    return Prop{key, Kind::ObjArr, &s, nullptr, -1, required};
}
Prop indices(const char* key, const char* ref) { return Prop{key, Kind::UintArr, nullptr, ref}; }
Prop boundedUint(const char* key, long long max) {
    Prop p = uintProp(key);
    p.max = max;
    return p;
}

const std::vector<long long> kComponentTypes = {5120, 5121, 5122, 5123, 5125, 5126};

// Leaves first: a shape is referenced by address from the shapes defined after it.
const Shape kAsset{{strProp("version", true), strProp("minVersion"), strProp("generator"), strProp("copyright")}};
const Shape kSparseIndices{{uintProp("bufferView", "bufferViews", true), boundedUint("byteOffset", kInt32Max),
                            intEnum("componentType", {5121, 5123, 5125}, true)}};
const Shape kSparseValues{{uintProp("bufferView", "bufferViews", true), boundedUint("byteOffset", kInt32Max)}};
const Shape kSparse{
    {boundedUint("count", kInt32Max), object("indices", kSparseIndices, true), object("values", kSparseValues, true)}};
const Shape kAccessor{{uintProp("bufferView", "bufferViews"), uintProp("byteOffset"),
                       intEnum("componentType", kComponentTypes, true), Prop{"normalized", Kind::Bool},
                       uintProp("count", nullptr, true),
                       strEnum("type", {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"}, true), numArr("max"),
                       numArr("min"), object("sparse", kSparse), strProp("name")}};
const Shape kAnimationTarget{
    {uintProp("node", "nodes"), strEnum("path", {"translation", "rotation", "scale", "weights"}, true)}};
const Shape kChannel{{uintProp("sampler", nullptr, true), object("target", kAnimationTarget, true)}};
const Shape kAnimationSampler{{uintProp("input", "accessors", true),
                               strEnum("interpolation", {"LINEAR", "STEP", "CUBICSPLINE"}),
                               uintProp("output", "accessors", true)}};
const Shape kAnimation{
    {objects("channels", kChannel, true), objects("samplers", kAnimationSampler, true), strProp("name")}};
const Shape kBuffer{{strProp("uri"), uintProp("byteLength", nullptr, true), strProp("name")}};
const Shape kBufferView{{uintProp("buffer", "buffers", true), uintProp("byteOffset"),
                         uintProp("byteLength", nullptr, true), boundedUint("byteStride", 252),
                         intEnum("target", {34962, 34963}), strProp("name")}};
const Shape kOrthographic{{numProp("xmag"), numProp("ymag"), numProp("zfar"), numProp("znear")}};
const Shape kPerspective{{numProp("aspectRatio"), numProp("yfov"), numProp("zfar"), numProp("znear")}};
const Shape kCamera{{object("orthographic", kOrthographic), object("perspective", kPerspective),
                     strEnum("type", {"perspective", "orthographic"}, true), strProp("name")}};
const Shape kImage{{strProp("uri"), strProp("mimeType"), uintProp("bufferView", "bufferViews"), strProp("name")}};
const Shape kTextureInfo{{uintProp("index", "textures", true), boundedUint("texCoord", kInt32Max)}};
const Shape kNormalTextureInfo{
    {uintProp("index", "textures", true), boundedUint("texCoord", kInt32Max), numProp("scale")}};
const Shape kOcclusionTextureInfo{
    {uintProp("index", "textures", true), boundedUint("texCoord", kInt32Max), numProp("strength")}};
const Shape kPbr{{numArr("baseColorFactor", 4), object("baseColorTexture", kTextureInfo), numProp("metallicFactor"),
                  numProp("roughnessFactor"), object("metallicRoughnessTexture", kTextureInfo)}};
const Shape kMaterial{{strProp("name"), object("pbrMetallicRoughness", kPbr),
                       object("normalTexture", kNormalTextureInfo), object("occlusionTexture", kOcclusionTextureInfo),
                       object("emissiveTexture", kTextureInfo), numArr("emissiveFactor", 3),
                       strEnum("alphaMode", {"OPAQUE", "MASK", "BLEND"}), numProp("alphaCutoff"),
                       Prop{"doubleSided", Kind::Bool}}};
const Shape kPrimitive{{Prop{"attributes", Kind::UintMap, nullptr, "accessors", -1, true},
                        uintProp("indices", "accessors"), uintProp("material", "materials"),
                        intEnum("mode", {0, 1, 2, 3, 4, 5, 6}), Prop{"targets", Kind::ObjArr, nullptr, "accessors"}}};
const Shape kMesh{{objects("primitives", kPrimitive, true), numArr("weights"), strProp("name")}};
const Shape kNodeLight{{uintProp("light", "extensions.KHR_lights_punctual.lights", true)}};
const Shape kNodeExtensions{{object("KHR_lights_punctual", kNodeLight)}};
const Shape kNode{{uintProp("camera", "cameras"), indices("children", "nodes"), uintProp("skin", "skins"),
                   numArr("matrix", 16), uintProp("mesh", "meshes"), numArr("rotation", 4), numArr("scale", 3),
                   numArr("translation", 3), numArr("weights"), strProp("name"),
                   object("extensions", kNodeExtensions)}};
const Shape kSampler{{intEnum("magFilter", {9728, 9729}), intEnum("minFilter", {9728, 9729, 9984, 9985, 9986, 9987}),
                      intEnum("wrapS", {33071, 33648, 10497}), intEnum("wrapT", {33071, 33648, 10497}),
                      strProp("name")}};
const Shape kScene{{indices("nodes", "nodes"), strProp("name")}};
const Shape kSkin{{uintProp("inverseBindMatrices", "accessors"), uintProp("skeleton", "nodes"),
                   Prop{"joints", Kind::UintArr, nullptr, "nodes", -1, true}, strProp("name")}};
const Shape kTexture{{uintProp("sampler", "samplers"), uintProp("source", "images"), strProp("name")}};
const Shape kSpot{{numProp("innerConeAngle"), numProp("outerConeAngle")}};
const Shape kLight{{strProp("name"), numArr("color", 3), numProp("intensity"), object("spot", kSpot),
                    strEnum("type", {"directional", "point", "spot"}, true), numProp("range")}};
const Shape kLightsPunctual{{objects("lights", kLight)}};
const Shape kRootExtensions{{object("KHR_lights_punctual", kLightsPunctual)}};
const Shape kRoot{{Prop{"extensionsUsed", Kind::StrArr}, Prop{"extensionsRequired", Kind::StrArr},
                   objects("accessors", kAccessor), objects("animations", kAnimation), object("asset", kAsset),
                   objects("buffers", kBuffer), objects("bufferViews", kBufferView), objects("cameras", kCamera),
                   objects("images", kImage), objects("materials", kMaterial), objects("meshes", kMesh),
                   objects("nodes", kNode), objects("samplers", kSampler), uintProp("scene", "scenes"),
                   objects("scenes", kScene), objects("skins", kSkin), objects("textures", kTexture),
                   object("extensions", kRootExtensions)}};

bool isUint(const json& x) {
    if (x.is_number_unsigned()) return true;
    return x.is_number_integer() && x.get<long long>() >= 0;
}

bool kindOk(const json& v, Kind k) {
    auto all = [&](auto pred) { return v.is_array() && std::all_of(v.begin(), v.end(), pred); };
    switch (k) {
        case Kind::Any:
            return true;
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
        case Kind::NumArr:
            return all([](const json& x) { return x.is_number(); });
        case Kind::UintArr:
            return all(isUint);
        case Kind::ObjArr:
            return all([](const json& x) { return x.is_object(); });
        case Kind::StrArr:
            return all([](const json& x) { return x.is_string(); });
        case Kind::UintMap:
            return v.is_object() && std::all_of(v.begin(), v.end(), isUint);
    }
    return false;
}

const char* kindName(Kind k) {
    switch (k) {
        case Kind::Any:
            return "a value";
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
        case Kind::NumArr:
            return "an array of numbers";
        case Kind::UintArr:
            return "an array of non-negative integers";
        case Kind::ObjArr:
            return "an array of objects";
        case Kind::StrArr:
            return "an array of strings";
        case Kind::UintMap:
            return "an object of non-negative integers";
    }
    return "?";
}

class Checker {
public:
    Checker(const json& root, const std::string& path) : m_root(root), m_path(path) {}

    Status object(const json& o, const Shape& shape, const std::string& where) const {
        if (!o.is_object()) return invalid(where + " must be an object");
        for (const Prop& p : shape.props) {
            auto it = o.find(p.key);
            const std::string w = where.empty() ? std::string(p.key) : where + "." + p.key;
            if (it == o.end()) {
                if (p.required) return invalid(w + " is missing");
                continue;
            }
            Status s = property(*it, p, w);
            if (!s) return s;
        }
        if (auto e = o.find("extensions"); e != o.end() && !e->is_object())
            return invalid((where.empty() ? std::string() : where + ".") + "extensions must be an object");
        return {};
    }

private:
    Status property(const json& v, const Prop& p, const std::string& w) const {
        if (!kindOk(v, p.kind)) return invalid(w + " must be " + kindName(p.kind));
        if (p.length >= 0 && int(v.size()) != p.length)
            return invalid(w + " must have " + std::to_string(p.length) + " elements");
        if (p.kind == Kind::Uint) return integer(v, p, w);
        if (p.kind == Kind::Str && !p.strings.empty() &&
            std::find(p.strings.begin(), p.strings.end(), v.get<std::string>()) == p.strings.end())
            return invalid(w + " '" + v.get<std::string>() + "' is not " + alternatives(p));
        if (p.kind == Kind::UintArr || p.kind == Kind::UintMap) {
            for (auto it = v.begin(); it != v.end(); ++it) {
                Status s =
                    integer(*it, p, w + (v.is_array() ? "[" + std::to_string(it - v.begin()) + "]" : "." + it.key()));
                if (!s) return s;
            }
        }
        if (p.kind == Kind::Obj && p.shape) return object(v, *p.shape, w);
        if (p.kind == Kind::ObjArr) {
            for (std::size_t i = 0; i < v.size(); ++i) {
                const std::string wi = w + "[" + std::to_string(i) + "]";
                Status s = p.shape ? object(v[i], *p.shape, wi) : targets(v[i], p, wi);
                if (!s) return s;
            }
        }
        return {};
    }

    // A morph target: attribute name -> accessor index.
    Status targets(const json& t, const Prop& p, const std::string& w) const {
        for (auto it = t.begin(); it != t.end(); ++it) {
            if (!isUint(*it)) return invalid(w + "." + it.key() + " must be a non-negative integer");
            Status s = integer(*it, p, w + "." + it.key());
            if (!s) return s;
        }
        return {};
    }

    Status integer(const json& v, const Prop& p, const std::string& w) const {
        const auto u = v.get<unsigned long long>();
        if (!p.ints.empty()) {
            if (std::find(p.ints.begin(), p.ints.end(), (long long)std::min<unsigned long long>(u, 1ULL << 62)) ==
                p.ints.end())
                return invalid(w + " " + std::to_string(u) + " is not " + alternatives(p));
            return {};
        }
        if (p.ref) {
            const std::size_t n = arraySize(p.ref);
            if (u >= n) return invalid(w + ": " + std::string(p.ref) + "[" + std::to_string(u) + "] does not exist");
            return {};
        }
        if (u > (unsigned long long)p.max)
            return invalid(w + " " + std::to_string(u) + " is larger than " + std::to_string(p.max));
        return {};
    }

    std::size_t arraySize(const std::string& ref) const {
        const json* node = &m_root;
        std::size_t start = 0;
        while (start <= ref.size()) {
            const std::size_t dot = std::min(ref.find('.', start), ref.size());
            auto it = node->find(ref.substr(start, dot - start));
            if (it == node->end()) return 0;
            node = &*it;
            start = dot + 1;
        }
        return node->is_array() ? node->size() : 0;
    }

    static std::string alternatives(const Prop& p) {
        std::vector<std::string> v = p.strings;
        for (long long i : p.ints) v.push_back(std::to_string(i));
        std::string s;
        for (std::size_t i = 0; i < v.size(); ++i) s += (i == 0 ? "" : i + 1 == v.size() ? " or " : ", ") + v[i];
        return s;
    }

    Error invalid(const std::string& msg) const { return makeError(ErrorCode::InputInvalid, msg, m_path); }

    const json& m_root;
    const std::string& m_path;
};

}  // namespace

Result<json> parseGltfJson(const std::string& text, const std::string& path) {
    bool too_deep = false;
    // The parser callback sees every opening bracket with its depth; past the limit the value
    // is discarded (nlohmann parses iteratively, so the scan itself cannot overflow).
    json::parser_callback_t depth_guard = [&](int depth, json::parse_event_t event, json&) {
        if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
            depth >= kMaxJsonDepth) {
            too_deep = true;
            return false;
        }
        return true;
    };
    json j = json::parse(text, depth_guard, false);
    if (too_deep)
        return makeError(ErrorCode::InputInvalid,
                         "the JSON nests arrays/objects deeper than " + std::to_string(kMaxJsonDepth) + " levels",
                         path);
    if (j.is_discarded() || !j.is_object())
        return makeError(ErrorCode::InputUnreadable, "not a glTF file (the JSON does not parse)", path);
    return j;
}

Status checkGltfDocument(const json& doc, const std::string& path) { return Checker(doc, path).object(doc, kRoot, ""); }

}  // namespace probe::gltf
