// SPDX-License-Identifier: Apache-2.0
// glTF 2.0 → world-space triangles, lights and cameras (docs/shadowbake.md#scene).
//
// loadGltfScene() runs named stages, each its own function: read and check the document
// (gltf_schema.cpp), load buffers through tinygltf (images are kept encoded), build node world
// transforms with the cycle checks, collect the scene's node instances, materials and their
// textures (gltf_materials.cpp), and per instance its light, camera, skin and primitives,
// which are flattened to triangles (morph targets, skinning, indices, texture coordinates,
// normals). tinygltf resolves buffers (external files, data URIs, the GLB BIN chunk); every
// index, accessor and buffer view is bound-checked here, tinygltf's own checks are not relied
// upon. Reference: the glTF 2.0 specification (Khronos, 2021), §3.5 (node hierarchy, TRS),
// §3.6 (accessors, sparse, normalized integers), §3.7.2 (primitive modes, strip/fan order),
// §3.7.3 (skins), §3.9 (alpha modes); KHR_mesh_quantization; KHR_lights_punctual.
#include <probe/gltf_scene.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "scene/gltf_accessor.h"
#include "scene/gltf_materials.h"
#include "scene/gltf_schema.h"

namespace probe {
namespace {

using json = nlohmann::json;
using gltf::AccessorReader;

// ---------------------------------------------------------------------------------------------
// Stage 1: the document

struct Document {
    std::string bytes;  // the whole file
    bool glb = false;
    json doc;
};

// The JSON text of a .gltf or .glb file.
Result<std::string> gltfJsonText(const std::string& bytes, bool glb, const std::string& path) {
    if (!glb) return bytes;
    auto u32 = [&](std::size_t off) {
        std::uint32_t v;
        std::memcpy(&v, bytes.data() + off, 4);
        return v;
    };
    if (bytes.size() < 20) return makeError(ErrorCode::InputUnreadable, "truncated GLB header", path);
    if (u32(4) != 2)
        return makeError(ErrorCode::Unsupported, "GLB version " + std::to_string(u32(4)) + " (only 2 is supported)",
                         path);
    const std::uint32_t chunk_len = u32(12);
    if (u32(16) != 0x4E4F534Au) return makeError(ErrorCode::InputUnreadable, "first GLB chunk is not JSON", path);
    if (std::uint64_t(chunk_len) + 20 > bytes.size())
        return makeError(ErrorCode::InputUnreadable, "truncated GLB JSON chunk", path);
    return bytes.substr(20, chunk_len);
}

Result<Document> readDocument(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return makeError(ErrorCode::InputUnreadable, "cannot open the glTF file (check the path)", path);
    Document d;
    d.bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    if (d.bytes.empty()) return makeError(ErrorCode::InputUnreadable, "the file is empty", path);
    d.glb = d.bytes.size() >= 4 && std::memcmp(d.bytes.data(), "glTF", 4) == 0;
    auto text = gltfJsonText(d.bytes, d.glb, path);
    if (!text) return text.error();
    auto j = gltf::parseGltfJson(*text, path);
    if (!j) return j.error();
    Status s = gltf::checkGltfDocument(*j, path);
    if (!s) return s.error();
    d.doc = std::move(*j);
    return d;
}

// Unsupported required extensions are errors, unknown ones notes.
Status checkRequiredExtensions(const json& doc, Scene& scene) {
    auto it = doc.find("extensionsRequired");
    if (it == doc.end()) return {};
    static const std::set<std::string> kKnown = {
        "KHR_lights_punctual", "KHR_mesh_quantization", "KHR_texture_transform",          "KHR_materials_unlit",
        "KHR_texture_basisu",  "EXT_texture_webp",      "KHR_materials_emissive_strength"};
    for (const auto& e : *it) {
        const std::string name = e.get<std::string>();
        if (name == "KHR_draco_mesh_compression" || name == "EXT_meshopt_compression" ||
            name == "KHR_meshopt_compression" || name == "EXT_mesh_gpu_instancing")
            return makeError(ErrorCode::Unsupported,
                             "requires the extension " + name +
                                 ", which shadowbake does not support (decompress the file first, e.g. gltfpack or "
                                 "gltf-transform)",
                             scene.path);
        if (!kKnown.count(name) && name.rfind("KHR_materials_", 0) != 0)
            scene.notes.push_back("required extension " + name + " is not known; geometry is read as plain glTF");
    }
    return {};
}

// ---------------------------------------------------------------------------------------------
// Stage 2: buffers through tinygltf, with a record of every file read

struct FsRecord {
    std::vector<std::string> files;
    std::filesystem::path root;        // confine_to, canonical; empty = anywhere
    std::vector<std::string> refused;  // files outside root
};

bool allowed(FsRecord& r, const std::string& file) {
    if (r.root.empty()) return true;
    std::error_code ec;
    const std::filesystem::path p = std::filesystem::weakly_canonical(file, ec);
    const auto mismatch = std::mismatch(r.root.begin(), r.root.end(), p.begin(), p.end());
    if (!ec && mismatch.first == r.root.end()) return true;
    if (std::find(r.refused.begin(), r.refused.end(), file) == r.refused.end()) r.refused.push_back(file);
    return false;
}

bool recordingRead(std::vector<unsigned char>* out, std::string* err, const std::string& filepath, void* user) {
    auto* r = static_cast<FsRecord*>(user);
    if (!allowed(*r, filepath)) {
        if (err) *err += "outside the allowed directory tree";
        return false;
    }
    const bool ok = tinygltf::ReadWholeFile(out, err, filepath, nullptr);
    if (ok) r->files.push_back(filepath);
    return ok;
}
bool plainExists(const std::string& abs_filename, void* user) {
    return allowed(*static_cast<FsRecord*>(user), abs_filename) && tinygltf::FileExists(abs_filename, nullptr);
}
// tinygltf's default expands paths with wordexp (shell syntax); file names are taken literally.
std::string literalPath(const std::string& p, void*) { return p; }
bool noWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "writing is disabled";
    return false;
}

Status loadModel(const Document& d, const std::string& path, const GltfLoadOptions& options, tinygltf::Model& model,
                 gltf::EncodedImages& images, Scene& scene) {
    tinygltf::TinyGLTF loader;
    FsRecord record;
    if (!options.confine_to.empty()) {
        std::error_code ec;
        record.root = std::filesystem::weakly_canonical(options.confine_to, ec);
        if (ec || !std::filesystem::is_directory(record.root))
            return makeError(ErrorCode::InvalidArgument, "the directory reads are confined to does not exist",
                             options.confine_to);
    }
    loader.SetFsCallbacks(tinygltf::FsCallbacks{&plainExists, &literalPath, &recordingRead, &noWrite, &record});
    loader.SetImageLoader(&gltf::keepImageBytes, &images);
    std::string err, warn;
    bool ok = false;
    try {
        const std::string base_dir =
            path.find('/') == std::string::npos ? std::string(".") : path.substr(0, path.rfind('/'));
        if (d.glb)
            ok =
                loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(d.bytes.data()),
                                            unsigned(d.bytes.size()), base_dir);
        else
            ok = loader.LoadASCIIFromString(&model, &err, &warn, d.bytes.data(), unsigned(d.bytes.size()), base_dir);
    } catch (const std::exception& e) {
        err = e.what();
        ok = false;
    }
    if (!record.refused.empty())
        return makeError(ErrorCode::InputInvalid,
                         "references " + record.refused.front() + ", which lies outside " + record.root.string() +
                             " (reads are confined to that directory tree)",
                         path);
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
    return {};
}

// ---------------------------------------------------------------------------------------------
// Stage 3: node world transforms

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
        const double len = glm::length(q);
        if (len > 0) q = q / len;
        r = glm::mat4_cast(q);
    }
    if (n.scale.size() == 3) s = glm::scale(glm::dmat4(1.0), glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    return t * r * s;
}

// Every node's parent (-1 for roots); the node graph must be a forest.
Result<std::vector<int>> nodeParents(const tinygltf::Model& model, const AccessorReader& L) {
    const std::size_t node_count = model.nodes.size();
    std::vector<int> parent(node_count, -1);
    for (std::size_t i = 0; i < node_count; ++i)
        for (int c : model.nodes[i].children) {
            if (c < 0 || std::size_t(c) >= node_count)
                return L.invalid("nodes[" + std::to_string(i) + "].children: node " + std::to_string(c) +
                                 " does not exist");
            if (std::size_t(c) == i) return L.invalid("node cycle: nodes[" + std::to_string(i) + "] is its own child");
            if (parent[std::size_t(c)] >= 0)
                return L.invalid("nodes[" + std::to_string(c) + "] has two parents (" +
                                 std::to_string(parent[std::size_t(c)]) + " and " + std::to_string(i) +
                                 "); the node graph must be a forest");
            parent[std::size_t(c)] = int(i);
        }
    return parent;
}

Result<std::vector<glm::dmat4>> nodeWorldTransforms(const tinygltf::Model& model, const AccessorReader& L) {
    auto parents = nodeParents(model, L);
    if (!parents) return parents.error();
    const std::vector<int>& parent = *parents;
    const std::size_t node_count = model.nodes.size();
    std::vector<glm::dmat4> world(node_count);
    std::vector<int> state(node_count, 0);  // 0 new, 1 in progress, 2 done
    for (std::size_t i = 0; i < node_count; ++i) {
        // walk up to a done node or a root, detecting cycles
        std::vector<int> chain;
        int n = int(i);
        while (n >= 0 && state[std::size_t(n)] != 2) {
            if (state[std::size_t(n)] == 1) return L.invalid("node cycle through nodes[" + std::to_string(n) + "]");
            state[std::size_t(n)] = 1;
            chain.push_back(n);
            n = parent[std::size_t(n)];
        }
        for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
            const std::size_t c = std::size_t(*it);
            const glm::dmat4 local = localMatrix(model.nodes[c]);
            if (!finite(local)) return L.invalid("nodes[" + std::to_string(c) + "] has a non-finite transform");
            world[c] = parent[c] >= 0 ? world[std::size_t(parent[c])] * local : local;
            state[c] = 2;
        }
    }
    return world;
}

// ---------------------------------------------------------------------------------------------
// Stage 4: the chosen scene's node instances, depth first in document order

Result<std::vector<int>> instancedNodes(const tinygltf::Model& model, const GltfLoadOptions& options,
                                        const AccessorReader& L, const std::string& path) {
    if (model.scenes.empty()) return L.invalid("the file has no scenes (nothing to render)");
    const int scene_index = options.scene >= 0 ? options.scene : (model.defaultScene >= 0 ? model.defaultScene : 0);
    if (std::size_t(scene_index) >= model.scenes.size())
        return makeError(ErrorCode::InvalidArgument,
                         "scene " + std::to_string(scene_index) + " does not exist (the file has " +
                             std::to_string(model.scenes.size()) + "; use --scene 0.." +
                             std::to_string(model.scenes.size() - 1) + ")",
                         path);
    const std::size_t node_count = model.nodes.size();
    const auto& roots = model.scenes[std::size_t(scene_index)].nodes;
    for (int r : roots)
        if (r < 0 || std::size_t(r) >= node_count)
            return L.invalid("scenes[" + std::to_string(scene_index) + "].nodes: node " + std::to_string(r) +
                             " does not exist");
    std::vector<int> instanced, stack(roots.rbegin(), roots.rend());
    std::vector<char> seen(node_count, 0);
    while (!stack.empty()) {
        const int n = stack.back();
        stack.pop_back();
        if (seen[std::size_t(n)]) return L.invalid("nodes[" + std::to_string(n) + "] is reached twice from the scene");
        seen[std::size_t(n)] = 1;
        instanced.push_back(n);
        const auto& ch = model.nodes[std::size_t(n)].children;
        stack.insert(stack.end(), ch.rbegin(), ch.rend());
    }
    return instanced;
}

// ---------------------------------------------------------------------------------------------
// Stage 5: lights and cameras of a node

Status collectLight(const json& doc, int n, const glm::dmat4& world, const AccessorReader& L, Scene& scene) {
    const json& jn = doc["nodes"][std::size_t(n)];
    if (!jn.contains("extensions") || !jn["extensions"].contains("KHR_lights_punctual")) return {};
    // the schema check guarantees the light exists
    const std::size_t li = jn["extensions"]["KHR_lights_punctual"]["light"].get<std::size_t>();
    const json& jl = doc["extensions"]["KHR_lights_punctual"]["lights"][li];
    SceneLight sl;
    sl.name = jl.value("name", std::string());
    sl.light_index = int(li);
    sl.node = n;
    sl.type = parseLightKind(jl["type"].get<std::string>()).value_or(LightKind::Directional);
    if (jl.contains("color"))
        sl.color = glm::dvec3(jl["color"][0].get<double>(), jl["color"][1].get<double>(), jl["color"][2].get<double>());
    sl.intensity = jl.value("intensity", 1.0);
    sl.range = jl.value("range", 0.0);
    if (jl.contains("spot")) {
        sl.inner_cone = jl["spot"].value("innerConeAngle", 0.0);
        sl.outer_cone = jl["spot"].value("outerConeAngle", 0.7853981633974483);
    }
    if (sl.type == LightKind::Spot && !(sl.outer_cone > 0.0 && sl.outer_cone <= 1.5707963267948966))
        return L.invalid("KHR_lights_punctual.lights[" + std::to_string(li) +
                         "].spot.outerConeAngle must be in (0, pi/2]");
    sl.world = world;
    scene.lights.push_back(sl);
    return {};
}

void collectCamera(const json& doc, const tinygltf::Node& node, int n, const glm::dmat4& world, Scene& scene) {
    if (node.camera < 0) return;
    const json& jc = doc["cameras"][std::size_t(node.camera)];  // exists (schema check)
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
    sc.world = world;
    scene.cameras.push_back(sc);
}

// ---------------------------------------------------------------------------------------------
// Stage 6: skins

// jointWorld[j] · inverseBindMatrix[j] for every joint of the node's skin (none without one).
Result<std::vector<glm::dmat4>> skinJointMatrices(const tinygltf::Model& model, const tinygltf::Node& node,
                                                  const std::vector<glm::dmat4>& world, AccessorReader& L) {
    std::vector<glm::dmat4> joint_mats;
    if (node.skin < 0) return joint_mats;
    const std::string sw = "skins[" + std::to_string(node.skin) + "]";
    const tinygltf::Skin& skin = model.skins[std::size_t(node.skin)];  // exists (schema check)
    std::vector<double> ibm;
    if (skin.inverseBindMatrices >= 0) {
        auto r = L.read(skin.inverseBindMatrices, 16, {TINYGLTF_COMPONENT_TYPE_FLOAT}, sw + ".inverseBindMatrices");
        if (!r) return r.error();
        ibm = std::move(*r);
        if (ibm.size() < skin.joints.size() * 16) return L.invalid(sw + ": fewer inverseBindMatrices than joints");
    }
    for (std::size_t k = 0; k < skin.joints.size(); ++k) {
        const int jn = skin.joints[k];
        if (jn < 0 || std::size_t(jn) >= model.nodes.size())
            return L.invalid(sw + ".joints: node " + std::to_string(jn) + " does not exist");
        const glm::dmat4 inv = ibm.empty() ? glm::dmat4(1.0) : glm::make_mat4(ibm.data() + 16 * k);
        joint_mats.push_back(world[std::size_t(jn)] * inv);
    }
    return joint_mats;
}

// ---------------------------------------------------------------------------------------------
// Stage 7: primitives flattened to triangles

const std::initializer_list<int> kPositionTypes = {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                                                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
const std::initializer_list<int> kNormalTypes = {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                                 TINYGLTF_COMPONENT_TYPE_SHORT};

// One node instance of a mesh.
struct MeshInstance {
    const tinygltf::Node& node;
    const tinygltf::Mesh& mesh;
    const glm::dmat4& world;
    std::vector<glm::dmat4> joints;  // skin joint matrices (empty without a skin)
};

// A primitive's vertices in world space.
struct PrimitiveVertices {
    std::vector<glm::dvec3> position;
    std::vector<glm::dmat4> skin;    // per-vertex blended skin matrices (empty: the node's world matrix)
    std::vector<double> uv;          // 2 per vertex, or empty
    std::vector<glm::dvec3> normal;  // unit (or zero: replaced by the face normal), or empty
    std::vector<std::uint32_t> index;

    const glm::dmat4& matrix(std::size_t v, const glm::dmat4& world) const { return skin.empty() ? world : skin[v]; }
};

class PrimitiveFlattener {
public:
    PrimitiveFlattener(const tinygltf::Model& model, AccessorReader& reader, const GltfLoadOptions& options,
                       Scene& scene)
        : m_model(model), L(reader), m_options(options), m_scene(scene) {}

    Status flatten(const MeshInstance& inst, const tinygltf::Primitive& prim, const std::string& pw) {
        const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
        if (mode <= TINYGLTF_MODE_LINE_STRIP) {
            m_scene.notes.push_back(pw + ": " + (mode == 0 ? "POINTS" : "LINES") +
                                    " primitive skipped (casts no shadow)");
            return {};
        }
        auto pos_it = prim.attributes.find("POSITION");
        if (pos_it == prim.attributes.end()) {
            m_scene.notes.push_back(pw + ": no POSITION attribute, skipped");
            return {};
        }
        auto P = L.read(pos_it->second, 3, kPositionTypes, pw + " POSITION");
        if (!P) return P.error();
        PROBE_TRY(applyMorphTargets(inst, prim, "POSITION", kPositionTypes, pw, *P));
        const std::size_t vcount = P->size() / 3;
        PrimitiveVertices pv;
        PROBE_TRY(skinMatrices(inst, prim, vcount, pw, pv));
        PROBE_TRY(worldPositions(*P, inst.world, pw, pv));
        PROBE_TRY(indices(prim, vcount, pw, pv));
        const std::uint32_t mat = prim.material >= 0 ? std::uint32_t(prim.material + 1) : 0;
        const SceneMaterial& sm = m_scene.materials[mat];
        if (sm.alpha_mode == AlphaMode::Blend && m_options.skip_blend) return {};
        if (sm.alpha_mode == AlphaMode::Mask && sm.texture < 0 && sm.base_alpha < sm.alpha_cutoff)
            return {};  // never covers
        PROBE_TRY(textureCoordinates(prim, sm, vcount, pw, pv));
        normals(inst, prim, vcount, pw, pv);
        assemble(mode, mat, inst.world, pv);
        return {};
    }

private:
    // Adds the weighted targets of `attribute` to `values` (weights from node.weights, else
    // mesh.weights, else 0). A target of a different size is an error.
    Status applyMorphTargets(const MeshInstance& inst, const tinygltf::Primitive& prim, const char* attribute,
                             std::initializer_list<int> types, const std::string& pw, std::vector<double>& values) {
        const std::vector<double>& src = !inst.node.weights.empty() ? inst.node.weights : inst.mesh.weights;
        for (std::size_t t = 0; t < prim.targets.size() && t < src.size(); ++t) {
            if (src[t] == 0.0) continue;
            auto ti = prim.targets[t].find(attribute);
            if (ti == prim.targets[t].end()) continue;
            const std::string what = pw + " morph target " + std::to_string(t) + " " + attribute;
            auto d = L.read(ti->second, 3, types, what);
            if (!d) return d.error();
            if (d->size() != values.size())
                return L.invalid(pw + ": morph target " + std::to_string(t) + " has a different vertex count");
            for (std::size_t k = 0; k < values.size(); ++k) values[k] += src[t] * (*d)[k];
        }
        return {};
    }

    // Σ_k w_k · joint[j_k] per vertex, over every JOINTS_n/WEIGHTS_n set.
    Status skinMatrices(const MeshInstance& inst, const tinygltf::Primitive& prim, std::size_t vcount,
                        const std::string& pw, PrimitiveVertices& pv) {
        if (inst.node.skin < 0 || !prim.attributes.count("JOINTS_0") || !prim.attributes.count("WEIGHTS_0")) return {};
        pv.skin.assign(vcount, glm::dmat4(0.0));
        for (int set = 0;; ++set) {
            auto ji = prim.attributes.find("JOINTS_" + std::to_string(set));
            auto wi = prim.attributes.find("WEIGHTS_" + std::to_string(set));
            if (ji == prim.attributes.end() || wi == prim.attributes.end()) break;
            auto J =
                L.read(ji->second, 4, {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                       pw + " JOINTS_" + std::to_string(set));
            if (!J) return J.error();
            auto W = L.read(wi->second, 4,
                            {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                            pw + " WEIGHTS_" + std::to_string(set));
            if (!W) return W.error();
            if (J->size() != vcount * 4 || W->size() != vcount * 4)
                return L.invalid(pw + ": JOINTS/WEIGHTS count differs from POSITION");
            for (std::size_t v = 0; v < vcount; ++v)
                for (std::size_t c = 0; c < 4; ++c) {
                    const double w = (*W)[v * 4 + c];
                    if (w == 0.0) continue;
                    const std::size_t jj = std::size_t((*J)[v * 4 + c]);
                    if (jj >= inst.joints.size())
                        return L.invalid(pw + ": joint index " + std::to_string(jj) + " is out of range");
                    pv.skin[v] += w * inst.joints[jj];
                }
        }
        return {};
    }

    Status worldPositions(const std::vector<double>& P, const glm::dmat4& world, const std::string& pw,
                          PrimitiveVertices& pv) const {
        const std::size_t vcount = P.size() / 3;
        pv.position.resize(vcount);
        for (std::size_t v = 0; v < vcount; ++v) {
            const glm::dvec4 q = pv.matrix(v, world) * glm::dvec4(P[3 * v], P[3 * v + 1], P[3 * v + 2], 1.0);
            if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
                return makeError(ErrorCode::InputInvalid,
                                 pw + ": vertex " + std::to_string(v) + " has a NaN/Inf position", m_scene.path);
            pv.position[v] = glm::dvec3(q);
        }
        return {};
    }

    Status indices(const tinygltf::Primitive& prim, std::size_t vcount, const std::string& pw, PrimitiveVertices& pv) {
        if (prim.indices < 0) {
            pv.index.resize(vcount);
            for (std::size_t k = 0; k < vcount; ++k) pv.index[k] = std::uint32_t(k);
            return {};
        }
        auto I = L.read(prim.indices, 1,
                        {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                         TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
                        pw + " indices");
        if (!I) return I.error();
        pv.index.resize(I->size());
        for (std::size_t k = 0; k < I->size(); ++k) {
            const double v = (*I)[k];
            if (v >= double(vcount))
                return L.invalid(pw + ": index " + std::to_string(std::uint64_t(v)) + " at position " +
                                 std::to_string(k) + " is out of range (" + std::to_string(vcount) + " vertices)");
            pv.index[k] = std::uint32_t(v);
        }
        return {};
    }

    // The base-colour texture coordinates. MASK coordinates decide coverage: a bad accessor is
    // an error. For other materials they only colour a render and must not change the shadow
    // geometry: a bad accessor is dropped.
    Status textureCoordinates(const tinygltf::Primitive& prim, const SceneMaterial& sm, std::size_t vcount,
                              const std::string& pw, PrimitiveVertices& pv) {
        if (prim.material < 0) return {};
        const auto& bct = m_model.materials[std::size_t(prim.material)].pbrMetallicRoughness.baseColorTexture;
        if (bct.index < 0) return {};
        auto ui = prim.attributes.find("TEXCOORD_" + std::to_string(bct.texCoord));
        if (ui == prim.attributes.end()) return {};
        const bool mask_uv = sm.alpha_mode == AlphaMode::Mask && sm.texture >= 0;
        auto U = L.read(
            ui->second, 2,
            {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
             TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT},
            pw + " TEXCOORD_" + std::to_string(bct.texCoord));
        if (!U) return mask_uv ? Status(U.error()) : Status();
        if (U->size() != vcount * 2)
            return mask_uv ? Status(L.invalid(pw + ": TEXCOORD count differs from POSITION")) : Status();
        pv.uv = std::move(*U);
        return {};
    }

    // World-space vertex normals (inverse transpose of the vertex's world matrix); like
    // non-MASK texture coordinates, an unreadable NORMAL (or NORMAL target) is dropped.
    void normals(const MeshInstance& inst, const tinygltf::Primitive& prim, std::size_t vcount, const std::string& pw,
                 PrimitiveVertices& pv) {
        auto ni = prim.attributes.find("NORMAL");
        if (ni == prim.attributes.end()) return;
        auto N = L.read(ni->second, 3, kNormalTypes, pw + " NORMAL");
        if (!N || N->size() != vcount * 3) return;
        if (!applyMorphTargets(inst, prim, "NORMAL", kNormalTypes, pw, *N)) return;
        pv.normal.resize(vcount);
        const glm::dmat3 node_it = glm::transpose(glm::inverse(glm::dmat3(inst.world)));
        for (std::size_t v = 0; v < vcount; ++v) {
            const glm::dvec3 nv((*N)[3 * v], (*N)[3 * v + 1], (*N)[3 * v + 2]);
            const glm::dmat3 it = pv.skin.empty() ? node_it : glm::transpose(glm::inverse(glm::dmat3(pv.skin[v])));
            const glm::dvec3 q = it * nv;
            const double len = glm::length(q);
            // zero / non-finite: replaced by the face normal at emit time
            pv.normal[v] = (std::isfinite(len) && len > 0.0) ? q / len : glm::dvec3(0.0);
        }
    }

    void emit(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t mat, const glm::dmat4& world,
              const PrimitiveVertices& pv) {
        SceneTriangle t;
        t.p[0] = pv.position[a];
        t.p[1] = pv.position[b];
        t.p[2] = pv.position[c];
        t.material = mat;
        const double det = glm::determinant(glm::dmat3(pv.matrix(a, world)));
        std::array<glm::dvec2, 3> tuv{};
        if (!pv.uv.empty())
            tuv = {glm::dvec2(pv.uv[2 * a], pv.uv[2 * a + 1]), glm::dvec2(pv.uv[2 * b], pv.uv[2 * b + 1]),
                   glm::dvec2(pv.uv[2 * c], pv.uv[2 * c + 1])};
        std::array<glm::dvec3, 3> tn{};
        if (!pv.normal.empty()) tn = {pv.normal[a], pv.normal[b], pv.normal[c]};
        if (det < 0) {
            std::swap(t.p[1], t.p[2]);
            std::swap(tuv[1], tuv[2]);
            std::swap(tn[1], tn[2]);
        }
        if (!pv.uv.empty()) {
            t.uv = std::int32_t(m_scene.uvs.size());
            m_scene.uvs.push_back(tuv);
        }
        if (!pv.normal.empty()) {
            glm::dvec3 fn = glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
            const double fl = glm::length(fn);
            fn = fl > 0.0 ? fn / fl : glm::dvec3(0.0, 1.0, 0.0);
            for (glm::dvec3& v : tn)
                if (v == glm::dvec3(0.0)) v = fn;
            t.n = std::int32_t(m_scene.normals.size());
            m_scene.normals.push_back(tn);
        }
        m_scene.triangles.push_back(t);
    }

    // Triangles in the orders of glTF 2.0 §3.7.2.1 for lists, strips and fans.
    void assemble(int mode, std::uint32_t mat, const glm::dmat4& world, const PrimitiveVertices& pv) {
        const std::vector<std::uint32_t>& idx = pv.index;
        const std::size_t ni = idx.size();
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            for (std::size_t k = 0; k + 2 < ni; k += 3) emit(idx[k], idx[k + 1], idx[k + 2], mat, world, pv);
        } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            for (std::size_t k = 0; k + 2 < ni; ++k) {
                if (k % 2 == 0)
                    emit(idx[k], idx[k + 1], idx[k + 2], mat, world, pv);
                else
                    emit(idx[k + 1], idx[k], idx[k + 2], mat, world, pv);
            }
        } else {
            for (std::size_t k = 1; k + 1 < ni; ++k) emit(idx[k], idx[k + 1], idx[0], mat, world, pv);
        }
    }

    const tinygltf::Model& m_model;
    AccessorReader& L;
    const GltfLoadOptions& m_options;
    Scene& m_scene;
};

// ---------------------------------------------------------------------------------------------
// Stage 8: every instance

Status collectInstances(const tinygltf::Model& model, const json& doc, const std::vector<int>& instanced,
                        const std::vector<glm::dmat4>& world, const GltfLoadOptions& options, AccessorReader& L,
                        Scene& scene) {
    PrimitiveFlattener flattener(model, L, options, scene);
    for (int n : instanced) {
        const tinygltf::Node& node = model.nodes[std::size_t(n)];
        const glm::dmat4& w = world[std::size_t(n)];
        PROBE_TRY(collectLight(doc, n, w, L, scene));
        collectCamera(doc, node, n, w, scene);
        if (node.mesh < 0) continue;
        auto joints = skinJointMatrices(model, node, world, L);
        if (!joints) return joints.error();
        const MeshInstance inst{node, model.meshes[std::size_t(node.mesh)], w, std::move(*joints)};
        const std::string mw = "meshes[" + std::to_string(node.mesh) + "]";
        for (std::size_t pi = 0; pi < inst.mesh.primitives.size(); ++pi)
            PROBE_TRY(
                flattener.flatten(inst, inst.mesh.primitives[pi], mw + ".primitives[" + std::to_string(pi) + "]"));
    }
    return {};
}

Status finishBounds(Scene& scene) {
    if (scene.triangles.empty())
        return makeError(ErrorCode::InputInvalid, "the scene has no triangles (nothing casts a shadow)", scene.path);
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const SceneTriangle& t : scene.triangles)
        for (const glm::dvec3& p : t.p) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    scene.bounds_min = lo;
    scene.bounds_max = hi;
    return {};
}

}  // namespace

Result<Scene> loadGltfScene(const std::string& path, const GltfLoadOptions& options) {
    auto doc = readDocument(path);
    if (!doc) return doc.error();
    Scene scene;
    scene.path = path;
    PROBE_TRY(checkRequiredExtensions(doc->doc, scene));
    tinygltf::Model model;
    gltf::EncodedImages images;
    PROBE_TRY(loadModel(*doc, path, options, model, images, scene));
    AccessorReader reader(model, path);
    auto world = nodeWorldTransforms(model, reader);
    if (!world) return world.error();
    auto instanced = instancedNodes(model, options, reader, path);
    if (!instanced) return instanced.error();
    PROBE_TRY(gltf::collectMaterials(model, doc->doc, images, reader, options, scene));
    PROBE_TRY(collectInstances(model, doc->doc, *instanced, *world, options, reader, scene));
    PROBE_TRY(finishBounds(scene));
    return scene;
}

}  // namespace probe
