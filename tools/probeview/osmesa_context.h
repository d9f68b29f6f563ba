// SPDX-License-Identifier: Apache-2.0
// An offscreen OpenGL core-profile context on OSMesa (Mesa's llvmpipe), with the GL entry points
// loaded through glad. NOTES-deps.md: link libOSMesa alone (no -lGL / -lOpenGL before it),
// OSMesaCreateContextAttribs for a core profile, OSMesaGetProcAddress as the loader.
//
// This header does not include any GL header, so it can be used next to <glad/gl.h>.
#pragma once

#include <memory>
#include <string>

#include <probe/error.h>

namespace probe::view {

/// Owns one OSMesa context, current on the creating thread from create() until destruction.
/// Rendering goes to framebuffer objects (gl_util.h); the context's own colour buffer is a
/// small dummy. Not thread-safe: use it on the thread that created it.
class OsMesaContext {
public:
    /// Creates a core-profile context of at least `major.minor` (default 3.3; llvmpipe gives 4.5),
    /// makes it current and loads the GL functions.
    /// Errors: ErrorCode::NotBuilt when OSMesa cannot create a core context (e.g. a Mesa
    /// without llvmpipe/softpipe), with the GL version it could give.
    static Result<std::unique_ptr<OsMesaContext>> create(int major = 3, int minor = 3);

    ~OsMesaContext();
    OsMesaContext(const OsMesaContext&) = delete;
    OsMesaContext& operator=(const OsMesaContext&) = delete;

    /// GL_VERSION, GL_RENDERER and GL_SHADING_LANGUAGE_VERSION of the context.
    const std::string& version() const { return m_version; }
    const std::string& renderer() const { return m_renderer; }
    const std::string& glslVersion() const { return m_glsl; }

private:
    OsMesaContext() = default;
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::string m_version, m_renderer, m_glsl;
};

}  // namespace probe::view
