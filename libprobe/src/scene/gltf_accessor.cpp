// SPDX-License-Identifier: Apache-2.0
#include "scene/gltf_accessor.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace probe::gltf {
namespace {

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

}  // namespace

Result<const unsigned char*> AccessorReader::viewBytes(int bv, std::size_t offset, std::size_t length,
                                                       const std::string& what) const {
    if (bv < 0 || std::size_t(bv) >= m_model.bufferViews.size())
        return invalid(what + ": bufferView " + std::to_string(bv) + " does not exist");
    const tinygltf::BufferView& view = m_model.bufferViews[std::size_t(bv)];
    if (view.buffer < 0 || std::size_t(view.buffer) >= m_model.buffers.size())
        return invalid("bufferViews[" + std::to_string(bv) + "]: buffer " + std::to_string(view.buffer) +
                       " does not exist");
    const tinygltf::Buffer& buf = m_model.buffers[std::size_t(view.buffer)];
    if (view.byteOffset > buf.data.size() || view.byteLength > buf.data.size() - view.byteOffset)
        return invalid("bufferViews[" + std::to_string(bv) + "] lies past the end of buffer " +
                       std::to_string(view.buffer) + " (" + std::to_string(buf.data.size()) + " bytes)");
    if (offset > view.byteLength || length > view.byteLength - offset)
        return invalid(what + " lies past the end of bufferViews[" + std::to_string(bv) + "]");
    return buf.data.data() + view.byteOffset + offset;
}

Status AccessorReader::readDense(const tinygltf::Accessor& a, int components, const std::string& w,
                                 std::vector<double>& out) const {
    const std::size_t count = a.count;
    const int cs = componentSize(a.componentType);
    const std::size_t elem = std::size_t(cs) * std::size_t(components);
    const tinygltf::BufferView* view = std::size_t(a.bufferView) < m_model.bufferViews.size()
                                           ? &m_model.bufferViews[std::size_t(a.bufferView)]
                                           : nullptr;
    const std::size_t stride = view && view->byteStride ? view->byteStride : elem;
    if (stride < elem) return invalid(w + ": byteStride " + std::to_string(stride) + " is smaller than the element");
    // count <= 2^31 and stride <= 252: the product cannot overflow
    auto bytes = viewBytes(a.bufferView, a.byteOffset, (count - 1) * stride + elem, w);
    if (!bytes) return bytes.error();
    out.assign(count * std::size_t(components), 0.0);
    const unsigned char* base = *bytes;
    for (std::size_t i = 0; i < count; ++i)
        for (int c = 0; c < components; ++c)
            out[i * std::size_t(components) + std::size_t(c)] =
                readComponent(base + i * stride + std::size_t(c) * std::size_t(cs), a.componentType, a.normalized);
    return {};
}

Status AccessorReader::readSparse(const tinygltf::Accessor& a, int components, const std::string& w,
                                  std::vector<double>& out) const {
    const auto& s = a.sparse;
    const std::size_t count = a.count;
    const int cs = componentSize(a.componentType);
    const std::size_t elem = std::size_t(cs) * std::size_t(components);
    if (s.count < 0 || std::size_t(s.count) > count) return invalid(w + ": sparse count exceeds the accessor count");
    const int ics = componentSize(s.indices.componentType);
    if (s.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
        s.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT ||
        s.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT || ics == 0)
        return invalid(w + ": sparse indices must be unsigned integers");
    auto ib = viewBytes(s.indices.bufferView, std::size_t(s.indices.byteOffset),
                        std::size_t(s.count) * std::size_t(ics), w + " sparse indices");
    if (!ib) return ib.error();
    auto vb = viewBytes(s.values.bufferView, std::size_t(s.values.byteOffset), std::size_t(s.count) * elem,
                        w + " sparse values");
    if (!vb) return vb.error();
    for (int k = 0; k < s.count; ++k) {
        const double di = readComponent(*ib + std::size_t(k) * std::size_t(ics), s.indices.componentType, false);
        const std::size_t idx = std::size_t(di);
        if (idx >= count) return invalid(w + ": sparse index " + std::to_string(idx) + " is out of range");
        for (int c = 0; c < components; ++c)
            out[idx * std::size_t(components) + std::size_t(c)] = readComponent(
                *vb + std::size_t(k) * elem + std::size_t(c) * std::size_t(cs), a.componentType, a.normalized);
    }
    return {};
}

Result<std::vector<double>> AccessorReader::read(int index, int components, std::initializer_list<int> allowed,
                                                 const std::string& what) {
    const std::string w = what + " (accessor " + std::to_string(index) + ")";
    if (index < 0 || std::size_t(index) >= m_model.accessors.size())
        return invalid(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = m_model.accessors[std::size_t(index)];
    const int nc = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
    if (nc != components)
        return invalid(w + " has " + std::to_string(nc) + " components, expected " + std::to_string(components));
    if (std::find(allowed.begin(), allowed.end(), a.componentType) == allowed.end())
        return invalid(w + " has unsupported componentType " + std::to_string(a.componentType));
    const std::size_t count = a.count;
    if (count > (std::size_t(1) << 31)) return invalid(w + ": count " + std::to_string(count) + " is absurd");
    std::vector<double> out;
    if (a.bufferView >= 0 && count > 0) {
        Status s = readDense(a, components, w, out);
        if (!s) return s.error();
    } else {
        // zeros (plus sparse values): nothing in the file bounds the count, the budget does
        if (count > kMaxViewlessElements - m_viewless_elements)
            return invalid(w + ": count " + std::to_string(count) + " without a bufferView exceeds the budget of " +
                           std::to_string(kMaxViewlessElements) + " such elements per file");
        m_viewless_elements += count;
        out.assign(count * std::size_t(components), 0.0);
    }
    if (a.sparse.isSparse) {
        Status s = readSparse(a, components, w, out);
        if (!s) return s.error();
    }
    return out;
}

}  // namespace probe::gltf
