// SPDX-License-Identifier: Apache-2.0
// The seam between OSMesa (whose header includes <GL/gl.h>) and glad (which must be the only GL
// header of a translation unit): osmesa_context.cpp passes OSMesaGetProcAddress in here.
#pragma once

#include <string>

namespace probe::view {

using GlProc = void (*)();
using GlGetProc = GlProc (*)(const char* name);

/// gladLoadGL(get_proc). Returns the loaded GL version as major*10+minor (0 on failure).
int loadGlFunctions(GlGetProc get_proc);

/// glGetString(GL_VERSION / GL_RENDERER / GL_SHADING_LANGUAGE_VERSION) through the loaded functions.
std::string glString(int which);  // 0 version, 1 renderer, 2 GLSL version

}  // namespace probe::view
