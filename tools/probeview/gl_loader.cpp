// SPDX-License-Identifier: Apache-2.0
#include "gl_loader.h"

#include <glad/gl.h>

namespace probe::view {

int loadGlFunctions(GlGetProc get_proc) {
    int v = gladLoadGL(reinterpret_cast<GLADloadfunc>(get_proc));
    if (v == 0) return 0;
    return GLAD_VERSION_MAJOR(v) * 10 + GLAD_VERSION_MINOR(v);
}

std::string glString(int which) {
    GLenum e = which == 0 ? GL_VERSION : which == 1 ? GL_RENDERER : GL_SHADING_LANGUAGE_VERSION;
    const GLubyte* s = glGetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
}

}  // namespace probe::view
