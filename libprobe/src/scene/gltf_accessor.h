// SPDX-License-Identifier: Apache-2.0
// Bound-checked reads of glTF accessors and buffer views from a tinygltf model
// (docs/shadowbake.md#scene): every count, stride and offset is checked against the bytes that
// exist before anything is allocated, and accessors without a buffer view (zeros plus sparse
// values) share one element budget per load.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include <probe/error.h>

// Returns the error of a Status-valued expression.
#ifndef PROBE_TRY
#define PROBE_TRY(expr)                                                                     \
    do {                                                                                    \
        if (::probe::Status probe_try_s = (expr); !probe_try_s) return probe_try_s.error(); \
    } while (0)
#endif

namespace probe::gltf {

/// Elements all accessors without a bufferView may have together in one load.
constexpr std::size_t kMaxViewlessElements = std::size_t(1) << 22;

class AccessorReader {
public:
    AccessorReader(const tinygltf::Model& model, const std::string& path) : m_model(model), m_path(path) {}

    Error invalid(const std::string& msg) const { return makeError(ErrorCode::InputInvalid, msg, m_path); }

    /// The byte range [offset, offset + length) of buffer view `bv`, bound-checked against the
    /// view and its buffer.
    Result<const unsigned char*> viewBytes(int bv, std::size_t offset, std::size_t length,
                                           const std::string& what) const;

    /// Accessor `index` as doubles, `components` per element (must match its type), with one of
    /// the `allowed` component types; normalized integers are converted (glTF 2.0 §3.11).
    Result<std::vector<double>> read(int index, int components, std::initializer_list<int> allowed,
                                     const std::string& what);

private:
    Status readDense(const tinygltf::Accessor& a, int components, const std::string& w, std::vector<double>& out) const;
    Status readSparse(const tinygltf::Accessor& a, int components, const std::string& w,
                      std::vector<double>& out) const;

    const tinygltf::Model& m_model;
    std::string m_path;
    std::size_t m_viewless_elements = 0;
};

}  // namespace probe::gltf
