// SPDX-License-Identifier: Apache-2.0
// Test helper (tests only): builds small glTF 2.0 files with nlohmann::json, so that every
// scene the shadow tests use is written out in the test itself with known geometry.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

namespace probe::test {

class GltfBuilder {
public:
    nlohmann::json doc;
    std::vector<std::uint8_t> bin;

    GltfBuilder() {
        doc["asset"] = {{"version", "2.0"}};
        doc["scene"] = 0;
        doc["scenes"] = nlohmann::json::array({nlohmann::json::object({{"nodes", nlohmann::json::array()}})});
    }

    int addBufferView(const void* data, std::size_t bytes, int stride = 0) {
        while (bin.size() % 4) bin.push_back(0);
        std::size_t off = bin.size();
        bin.resize(off + bytes);
        std::memcpy(bin.data() + off, data, bytes);
        nlohmann::json bv = {{"buffer", 0}, {"byteOffset", off}, {"byteLength", bytes}};
        if (stride) bv["byteStride"] = stride;
        doc["bufferViews"].push_back(bv);
        return int(doc["bufferViews"].size()) - 1;
    }
    int addAccessor(int bv, int component_type, std::size_t count, const char* type, std::size_t offset = 0,
                    bool normalized = false) {
        nlohmann::json a = {{"componentType", component_type}, {"count", count}, {"type", type}};
        if (bv >= 0) a["bufferView"] = bv;
        if (offset) a["byteOffset"] = offset;
        if (normalized) a["normalized"] = true;
        doc["accessors"].push_back(a);
        return int(doc["accessors"].size()) - 1;
    }
    int addPositions(const std::vector<glm::vec3>& p) {
        int bv = addBufferView(p.data(), p.size() * sizeof(glm::vec3));
        int a = addAccessor(bv, 5126, p.size(), "VEC3");
        glm::vec3 lo(1e30f), hi(-1e30f);
        for (auto& v : p) {
            lo = glm::min(lo, v);
            hi = glm::max(hi, v);
        }
        doc["accessors"][a]["min"] = {lo.x, lo.y, lo.z};
        doc["accessors"][a]["max"] = {hi.x, hi.y, hi.z};
        return a;
    }
    int addIndices(const std::vector<std::uint32_t>& idx) {
        int bv = addBufferView(idx.data(), idx.size() * 4);
        return addAccessor(bv, 5125, idx.size(), "SCALAR");
    }
    int addMesh(nlohmann::json primitive) {
        doc["meshes"].push_back({{"primitives", nlohmann::json::array({primitive})}});
        return int(doc["meshes"].size()) - 1;
    }
    int addTriangles(const std::vector<glm::vec3>& p, const std::vector<std::uint32_t>& idx, int material = -1) {
        nlohmann::json prim = {{"attributes", {{"POSITION", addPositions(p)}}}};
        if (!idx.empty()) prim["indices"] = addIndices(idx);
        if (material >= 0) prim["material"] = material;
        return addMesh(prim);
    }
    int addNode(nlohmann::json node, bool root = true) {
        doc["nodes"].push_back(node);
        int n = int(doc["nodes"].size()) - 1;
        if (root) doc["scenes"][0]["nodes"].push_back(n);
        return n;
    }
    int addLight(nlohmann::json light) {
        doc["extensionsUsed"] = {"KHR_lights_punctual"};
        doc["extensions"]["KHR_lights_punctual"]["lights"].push_back(light);
        return int(doc["extensions"]["KHR_lights_punctual"]["lights"].size()) - 1;
    }
    /// Writes `dir/name.gltf` and `dir/name.bin`; returns the .gltf path.
    std::string write(const std::string& dir, const std::string& name) {
        std::filesystem::create_directories(dir);
        nlohmann::json d = doc;
        if (!bin.empty()) {
            d["buffers"] = {{{"byteLength", bin.size()}, {"uri", name + ".bin"}}};
            std::ofstream b(dir + "/" + name + ".bin", std::ios::binary);
            b.write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
        }
        std::string path = dir + "/" + name + ".gltf";
        std::ofstream f(path, std::ios::binary);
        f << d.dump(1);
        return path;
    }
};

/// Quad corners (two triangles, counter-clockwise seen from +normal) centred at c spanning u, v.
inline void appendQuad(std::vector<glm::vec3>& p, std::vector<std::uint32_t>& idx, glm::vec3 c, glm::vec3 u,
                       glm::vec3 v) {
    std::uint32_t b = std::uint32_t(p.size());
    p.push_back(c - u - v);
    p.push_back(c + u - v);
    p.push_back(c + u + v);
    p.push_back(c - u + v);
    for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) idx.push_back(b + k);
}

/// Axis-aligned box [lo, hi] as 12 outward-facing triangles.
inline void appendBox(std::vector<glm::vec3>& p, std::vector<std::uint32_t>& idx, glm::vec3 lo, glm::vec3 hi) {
    glm::vec3 c = 0.5f * (lo + hi), h = 0.5f * (hi - lo);
    appendQuad(p, idx, c + glm::vec3(h.x, 0, 0), glm::vec3(0, 0, -h.z), glm::vec3(0, h.y, 0));
    appendQuad(p, idx, c - glm::vec3(h.x, 0, 0), glm::vec3(0, 0, h.z), glm::vec3(0, h.y, 0));
    appendQuad(p, idx, c + glm::vec3(0, h.y, 0), glm::vec3(h.x, 0, 0), glm::vec3(0, 0, -h.z));
    appendQuad(p, idx, c - glm::vec3(0, h.y, 0), glm::vec3(h.x, 0, 0), glm::vec3(0, 0, h.z));
    appendQuad(p, idx, c + glm::vec3(0, 0, h.z), glm::vec3(h.x, 0, 0), glm::vec3(0, h.y, 0));
    appendQuad(p, idx, c - glm::vec3(0, 0, h.z), glm::vec3(-h.x, 0, 0), glm::vec3(0, h.y, 0));
}

}  // namespace probe::test
