// SPDX-License-Identifier: Apache-2.0
#include "osmesa_context.h"

#include <vector>

#include <GL/osmesa.h>

#include "gl_loader.h"

namespace probe::view {

struct OsMesaContext::Impl {
    OSMesaContext ctx = nullptr;
    std::vector<unsigned char> buffer;  // the context's default colour buffer (unused: FBOs)
    ~Impl() {
        if (ctx) OSMesaDestroyContext(ctx);
    }
};

Result<std::unique_ptr<OsMesaContext>> OsMesaContext::create(int major, int minor) {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           major,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           minor,
                           0};
    auto impl = std::make_unique<Impl>();
    impl->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!impl->ctx)
        return makeError(ErrorCode::NotBuilt, "OSMesa could not create an OpenGL " + std::to_string(major) + "." +
                                                  std::to_string(minor) +
                                                  " core-profile context (needs Mesa's llvmpipe or softpipe; "
                                                  "try GALLIUM_DRIVER=llvmpipe)");
    constexpr int kDummySize = 16;
    impl->buffer.assign(kDummySize * kDummySize * 4, 0);
    if (!OSMesaMakeCurrent(impl->ctx, impl->buffer.data(), GL_UNSIGNED_BYTE, kDummySize, kDummySize))
        return makeError(ErrorCode::NotBuilt, "OSMesaMakeCurrent failed");
    if (loadGlFunctions(reinterpret_cast<GlGetProc>(&OSMesaGetProcAddress)) < major * 10 + minor)
        return makeError(ErrorCode::NotBuilt, "could not load the OpenGL " + std::to_string(major) + "." +
                                                  std::to_string(minor) + " functions through OSMesaGetProcAddress");
    std::unique_ptr<OsMesaContext> c(new OsMesaContext());
    c->m_impl = std::move(impl);
    c->m_version = glString(0);
    c->m_renderer = glString(1);
    c->m_glsl = glString(2);
    if (c->m_version.empty())
        return makeError(ErrorCode::NotBuilt,
                         "glGetString(GL_VERSION) returned NULL (is libGL linked before libOSMesa?)");
    return c;
}

OsMesaContext::~OsMesaContext() = default;

}  // namespace probe::view
