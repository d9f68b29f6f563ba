// SPDX-License-Identifier: Apache-2.0
// probediff's side of the files: what kind of output a file is (docs/probediff.md#kinds) and
// reading it into the plain data libprobe's diff functions take.
#pragma once

#include <string>
#include <vector>

#include <probe/diff.h>
#include <probe/env_input.h>
#include <probe/error.h>
#include <probe/irradiance.h>
#include <probe/ktx2.h>
#include <probe/sh_document.h>
#include <probe/shadow_sidecar.h>

namespace probe::diff_tool {

enum class Kind { Sh, Environment, Shadow, Cube };

/// The kind's name in reports: "sh", "environment", "shadow", "cube".
const char* kindName(Kind k);

/// A file read as its kind.
struct Input {
    Kind kind = Kind::Sh;
    std::string path;
    ShDocument sh;  ///< has its radiance
    EnvImage env;
    ShadowSidecar shadow;
    KtxCube cube;  ///< a prefiltered cube mip chain (specular's KTX2)
};

/// Detects the kind of `path` and reads it; a path with %s names six cube faces (px nx py ny pz nz).
/// Errors: InputUnreadable (missing, unreadable), InputInvalid / Unsupported (a JSON or image of
/// no comparable kind: SH profiles, a bare shadow-map EXR, ...), with Error::path set.
Result<Input> readInput(const std::string& path);

}  // namespace probe::diff_tool
