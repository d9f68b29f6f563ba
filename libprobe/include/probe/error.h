// SPDX-License-Identifier: Apache-2.0
// Errors as values: probe::Error and probe::Result<T>. No exception crosses the libprobe API;
// the library never prints and never exits.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <variant>

namespace probe {

/// What went wrong, for programs. Each code maps to one CLI exit code (exitCodeFor()).
enum class ErrorCode {
    InvalidArgument,  ///< a caller passed a bad value (usage error, exit 1)
    InputUnreadable,  ///< file missing, unreadable, truncated or corrupt (exit 2)
    InputInvalid,     ///< file readable but its content is invalid for the request (exit 2)
    Unsupported,      ///< a valid file that uses something we do not support (exit 2)
    NonFinite,        ///< NaN/Inf data under the `error` policy (exit 2)
    NotBuilt,         ///< the feature was not compiled in (exit 3)
    OutputFailed,     ///< an output could not be written (exit 4)
};

/// What the caller can change to get past an error, for a front end to phrase in its own terms
/// (a command-line tool names its option). libprobe's messages describe the file and the problem
/// and name no option and no tool (docs/architecture.md#the-dependency-rule); the hint is
/// where that knowledge lives instead.
enum class ErrorHint {
    None,
    Layout,                ///< the environment layout could not be detected: give it
    LayoutSquare,          ///< a square map: give the layout, angular or mirror ball
    LatLongConvention,     ///< the lat-long convention attribute is unknown: give it
    Channels,              ///< the EXR holds several layers or parts: choose one
    MaxPixels,             ///< the image exceeds the pixel limit: raise it
    NonfiniteZero,         ///< NaN/Inf pixels: accept them as black
    NonfiniteZeroOrClamp,  ///< NaN/Inf pixels: accept them as black or clamped
    Negative,              ///< negative pixels: keep them or set them to 0
    ShDocument,            ///< the file is not the SH JSON document (docs/shproject.md#json-output)
    ShadowSidecar,         ///< the file is not the shadow-map sidecar (docs/shadowbake.md#json-sidecar)
    SceneIndex,            ///< the requested glTF scene does not exist: choose one of the file's
    Light,                 ///< the scene has no light to bake: give one
    LightNotFound,         ///< no scene light has the requested name or index: choose another or give one
};

/// An error: the code is for programs, the message for people. `path` names the file
/// concerned (may be empty); the message does not repeat it. `hint` says what the caller can
/// change (ErrorHint::None when nothing).
struct Error {
    ErrorCode code = ErrorCode::InputInvalid;
    std::string message;
    std::string path;
    ErrorHint hint = ErrorHint::None;
};

/// CLI exit code for an error code (1 usage, 2 input, 3 not built, 4 output:
/// docs/conventions.md#input-errors-exit-codes-and-limits).
constexpr int exitCodeFor(ErrorCode c) {
    switch (c) {
        case ErrorCode::InvalidArgument:
            return 1;
        case ErrorCode::NotBuilt:
            return 3;
        case ErrorCode::OutputFailed:
            return 4;
        default:
            return 2;
    }
}

inline Error makeError(ErrorCode code, std::string message, std::string path = {}, ErrorHint hint = ErrorHint::None) {
    return Error{code, std::move(message), std::move(path), hint};
}

/// std::expected-style result: holds either a T or an Error.
template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : m_v(std::in_place_index<0>, std::move(value)) {}
    Result(Error error) : m_v(std::in_place_index<1>, std::move(error)) {}
    bool ok() const { return m_v.index() == 0; }
    explicit operator bool() const { return ok(); }
    T& value() & { return std::get<0>(m_v); }
    const T& value() const& { return std::get<0>(m_v); }
    T&& value() && { return std::get<0>(std::move(m_v)); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    const Error& error() const { return std::get<1>(m_v); }

private:
    std::variant<T, Error> m_v;
};

/// Result<void>: success or an Error.
template <>
class [[nodiscard]] Result<void> {
public:
    Result() = default;
    Result(Error error) : m_err(std::move(error)), m_ok(false) {}
    bool ok() const { return m_ok; }
    explicit operator bool() const { return m_ok; }
    const Error& error() const { return m_err; }

private:
    Error m_err;
    bool m_ok = true;
};

using Status = Result<void>;

}  // namespace probe

/// Returns the error of a Status-valued expression from the enclosing function (whose result is
/// a Status or a Result<T>): `PROBE_TRY(checkSomething(x));`.
#define PROBE_CAT2(a, b) a##b
#define PROBE_CAT(a, b) PROBE_CAT2(a, b)
#define PROBE_TRY_IMPL(expr, var)     \
    do {                              \
        Status var = (expr);          \
        if (!var) return var.error(); \
    } while (0)
#define PROBE_TRY(expr) PROBE_TRY_IMPL(expr, PROBE_CAT(probe_try_, __COUNTER__))

/// Always-on check for programmer errors (never for bad input).
#define PROBE_ASSERT(cond, msg)                                                                           \
    do {                                                                                                  \
        if (!(cond)) {                                                                                    \
            std::fprintf(stderr, "%s:%d: PROBE_ASSERT(%s) failed: %s\n", __FILE__, __LINE__, #cond, msg); \
            std::abort();                                                                                 \
        }                                                                                                 \
    } while (0)
#ifndef NDEBUG
#define PROBE_DCHECK(cond, msg) PROBE_ASSERT(cond, msg)
#else
#define PROBE_DCHECK(cond, msg) ((void)0)
#endif
