// SPDX-License-Identifier: Apache-2.0
// Bash completion scripts generated from a tool's own CLI11 option table (docs/build.md#completions).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace probe::cli {

/// A bash script defining `_probe_complete_<tool>` and `complete -F` for `tool`: every option name
/// of `app` after `-`, the values of enumerated options (CLI::IsMember, read back from the option's
/// type name `TYPE:{a,b,c}`) after those options, file names after other options that take a value
/// and for positionals.
std::string bashCompletion(const CLI::App& app, const std::string& tool);

}  // namespace probe::cli
