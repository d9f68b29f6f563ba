// SPDX-License-Identifier: Apache-2.0
#include "gltf_samples.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include <probe/image_io.h>

namespace probe::samples {
namespace {

using Json = nlohmann::ordered_json;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr const char* kBinName = "ground_box.bin";
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr int kFloat = 5126;
constexpr int kUnsignedShort = 5123;

struct MeshData {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<std::uint16_t> indices;
};

// A quad centred at `centre` with normal n, spanning +-half_u along u = cross(v, n) and +-half_v
// along v; counter-clockwise seen from the side n points to (u x v = n).
void addQuad(MeshData& m, glm::vec3 centre, glm::vec3 n, glm::vec3 v, float half_u, float half_v) {
    const glm::vec3 u = glm::cross(v, n);
    const auto base = static_cast<std::uint16_t>(m.positions.size());
    const float su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; ++k) {
        m.positions.push_back(centre + su[k] * half_u * u + sv[k] * half_v * v);
        m.normals.push_back(n);
    }
    for (int k : {0, 1, 2, 0, 2, 3}) m.indices.push_back(static_cast<std::uint16_t>(base + k));
}

MeshData groundMesh() {
    MeshData m;
    addQuad(m, {0, 0, 0}, {0, 1, 0}, {0, 0, -1}, 5.0f, 5.0f);  // 10 x 10 m at y = 0
    return m;
}

MeshData boxMesh() {
    // Unit cube centred on its node's origin (the node lifts it by 0.5 m onto the ground).
    MeshData m;
    const glm::vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const glm::vec3& n : normals) {
        const glm::vec3 v = std::abs(n.y) > 0.5f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
        addQuad(m, 0.5f * n, n, v, 0.5f, 0.5f);
    }
    return m;
}

// Appends raw bytes, padded to 4-byte alignment; returns the offset.
size_t append(std::vector<std::uint8_t>& buf, const void* data, size_t bytes) {
    const size_t offset = buf.size();
    buf.resize(offset + bytes);
    std::memcpy(buf.data() + offset, data, bytes);
    while (buf.size() % 4) buf.push_back(0);
    return offset;
}

std::string base64(const std::vector<std::uint8_t>& in) {
    static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < in.size(); i += 3) {
        const std::uint32_t b0 = in[i], b1 = i + 1 < in.size() ? in[i + 1] : 0, b2 = i + 2 < in.size() ? in[i + 2] : 0;
        const std::uint32_t triple = (b0 << 16) | (b1 << 8) | b2;
        out += kAlphabet[(triple >> 18) & 63];
        out += kAlphabet[(triple >> 12) & 63];
        out += i + 1 < in.size() ? kAlphabet[(triple >> 6) & 63] : '=';
        out += i + 2 < in.size() ? kAlphabet[triple & 63] : '=';
    }
    return out;
}

Json vec(const glm::vec3& v) { return Json::array({v.x, v.y, v.z}); }
Json quat(const glm::dquat& q) { return Json::array({q.x, q.y, q.z, q.w}); }  // glTF order x, y, z, w

// Rotation whose -Z axis points along `forward` (glTF cameras and lights look down -Z), +Y up.
glm::dquat lookRotation(const glm::dvec3& forward) {
    return glm::quatLookAtRH(glm::normalize(forward), glm::dvec3(0.0, 1.0, 0.0));
}

struct Buffers {
    std::vector<std::uint8_t> bytes;
    Json buffer_views = Json::array();
    Json accessors = Json::array();

    int view(size_t offset, size_t length, int target) {
        buffer_views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}, {"target", target}});
        return static_cast<int>(buffer_views.size()) - 1;
    }
    // Positions, normals and indices of one mesh; returns the primitive's attribute JSON.
    Json addMesh(const MeshData& m, int material) {
        glm::vec3 lo = m.positions[0], hi = m.positions[0];
        for (const auto& p : m.positions) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        const size_t vbytes = m.positions.size() * sizeof(glm::vec3);
        const int pv = view(append(bytes, m.positions.data(), vbytes), vbytes, kArrayBuffer);
        const int nv = view(append(bytes, m.normals.data(), vbytes), vbytes, kArrayBuffer);
        const size_t ibytes = m.indices.size() * sizeof(std::uint16_t);
        const int iv = view(append(bytes, m.indices.data(), ibytes), ibytes, kElementArrayBuffer);
        const int count = static_cast<int>(m.positions.size());
        accessors.push_back({{"bufferView", pv},
                             {"componentType", kFloat},
                             {"count", count},
                             {"type", "VEC3"},
                             {"min", vec(lo)},
                             {"max", vec(hi)}});
        accessors.push_back({{"bufferView", nv}, {"componentType", kFloat}, {"count", count}, {"type", "VEC3"}});
        accessors.push_back({{"bufferView", iv},
                             {"componentType", kUnsignedShort},
                             {"count", static_cast<int>(m.indices.size())},
                             {"type", "SCALAR"}});
        const int a = static_cast<int>(accessors.size());
        return {{"attributes", {{"POSITION", a - 3}, {"NORMAL", a - 2}}},
                {"indices", a - 1},
                {"mode", 4},
                {"material", material}};
    }
};

Buffers sceneBuffers(Json& meshes) {
    Buffers b;
    meshes.push_back({{"name", "Ground"}, {"primitives", Json::array({b.addMesh(groundMesh(), 0)})}});
    meshes.push_back({{"name", "Box"}, {"primitives", Json::array({b.addMesh(boxMesh(), 1)})}});
    return b;
}

Json material(const char* name, double r, double g, double bl) {
    return {{"name", name},
            {"pbrMetallicRoughness",
             {{"baseColorFactor", {r, g, bl, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}};
}

}  // namespace

Status writeGroundBoxScene(const std::string& dir, const std::string& name, SceneLight light, bool external_bin) {
    Json meshes = Json::array();
    Buffers buffers = sceneBuffers(meshes);

    Json nodes = Json::array();
    nodes.push_back({{"name", "Ground"}, {"mesh", 0}});
    nodes.push_back({{"name", "Box"}, {"mesh", 1}, {"translation", {0.0, 0.5, 0.0}}});
    // Camera at (6, 4, 8) looking at the box centre (0, 0.5, 0).
    const glm::dvec3 eye(6.0, 4.0, 8.0), target(0.0, 0.5, 0.0);
    nodes.push_back({{"name", "Camera"},
                     {"camera", 0},
                     {"translation", {eye.x, eye.y, eye.z}},
                     {"rotation", quat(lookRotation(target - eye))}});
    Json scene_nodes = Json::array({0, 1, 2});

    Json root;
    root["asset"] = {{"version", "2.0"}, {"generator", "probe_make_samples 0.1.0"}};
    Json lights = Json::array();
    switch (light) {
        case SceneLight::None:
            break;
        case SceneLight::Directional: {
            // Travels along the node's -Z: pitched 45 degrees down, then yawed 30 degrees about +Y,
            // i.e. direction (-sin30 cos45, -sin45, -cos30 cos45) = (-0.35355, -0.70711, -0.61237).
            const glm::dquat q =
                glm::angleAxis(30.0 * kDeg, glm::dvec3(0, 1, 0)) * glm::angleAxis(-45.0 * kDeg, glm::dvec3(1, 0, 0));
            lights.push_back(
                {{"name", "Sun"}, {"type", "directional"}, {"color", {1.0, 0.95, 0.9}}, {"intensity", 3.0}});
            nodes.push_back(
                {{"name", "Sun"}, {"rotation", quat(q)}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
            break;
        }
        case SceneLight::Spot: {
            const glm::dvec3 pos(2.5, 4.0, 2.5);
            lights.push_back({{"name", "Spot"},
                              {"type", "spot"},
                              {"color", {1.0, 0.95, 0.8}},
                              {"intensity", 400.0},
                              {"spot", {{"innerConeAngle", 0.35}, {"outerConeAngle", 0.5}}}});
            nodes.push_back({{"name", "Spot"},
                             {"translation", {pos.x, pos.y, pos.z}},
                             {"rotation", quat(lookRotation(target - pos))},
                             {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
            break;
        }
        case SceneLight::Point: {
            lights.push_back({{"name", "Point"}, {"type", "point"}, {"color", {1.0, 0.9, 0.8}}, {"intensity", 150.0}});
            nodes.push_back({{"name", "Point"},
                             {"translation", {1.5, 3.0, -1.0}},
                             {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
            break;
        }
    }
    if (light != SceneLight::None) {
        scene_nodes.push_back(3);
        root["extensionsUsed"] = Json::array({"KHR_lights_punctual"});
        root["extensions"] = {{"KHR_lights_punctual", {{"lights", lights}}}};
    }
    root["scene"] = 0;
    root["scenes"] = Json::array({{{"name", name}, {"nodes", scene_nodes}}});
    root["nodes"] = nodes;
    root["cameras"] =
        Json::array({{{"name", "Camera"},
                      {"type", "perspective"},
                      {"perspective", {{"yfov", 0.8}, {"aspectRatio", 1.5}, {"znear", 0.1}, {"zfar", 100.0}}}}});
    root["meshes"] = meshes;
    root["materials"] = Json::array({material("Ground", 0.8, 0.8, 0.8), material("Box", 0.8, 0.35, 0.2)});
    const std::string uri =
        external_bin ? std::string(kBinName) : "data:application/octet-stream;base64," + base64(buffers.bytes);
    root["buffers"] = Json::array({{{"byteLength", buffers.bytes.size()}, {"uri", uri}}});
    root["bufferViews"] = buffers.buffer_views;
    root["accessors"] = buffers.accessors;

    if (external_bin) {
        const std::string bin(buffers.bytes.begin(), buffers.bytes.end());
        if (Status s = writeTextAtomic(dir + "/" + kBinName, bin); !s) return s;
    }
    return writeTextAtomic(dir + "/" + name + ".gltf", root.dump(2) + "\n");
}

}  // namespace probe::samples
