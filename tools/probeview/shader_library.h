// SPDX-License-Identifier: Apache-2.0
// The GLSL of shaders/, embedded at build time (generated/probe_shaders.h). Shaders use
// `#include "file.glsl"` lines (the form GL_ARB_shading_language_include and glslang use);
// they are expanded here from the embedded table, each file at most once.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <probe/error.h>

namespace probe::view {

/// Names of all embedded shader files ("scene.frag", "sh_irradiance.glsl", ...).
std::vector<std::string> embeddedShaderNames();

/// The raw text of an embedded file, or nullptr-like empty view with found = false.
bool embeddedShader(std::string_view name, std::string_view& source);

/// The source of `name` with its `#include "x"` lines expanded recursively (each file once),
/// and `defines` ("NAME VALUE" strings) inserted as #define lines after the #version line.
/// Errors: ErrorCode::InvalidArgument (unknown file or include; a programming error).
Result<std::string> expandShader(std::string_view name, const std::vector<std::string>& defines = {});

}  // namespace probe::view
