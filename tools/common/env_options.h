// SPDX-License-Identifier: Apache-2.0
// The options the tools share, declared once (docs/cli.md#shared-options): the environment input
// (inputs or --faces, layout and lat-long convention, frame adjustments, colour, the non-finite
// and negative-pixel policies, --max-pixels, --channels), --threads, and the SH window.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <probe/env_input.h>
#include <probe/sh.h>

#include "cli_common.h"

namespace probe::cli {

struct EnvFlags {
    std::vector<std::string> inputs;
    std::string faces, layout = "auto", convention, up = "y", rotate, colorspace, working_space = "lin_rec709";
    std::string nonfinite = "error", negative = "keep", channels;
    double rotate_y = 0.0, clamp = 0.0;
    bool flip_x = false;
    int threads = 0;
    long long max_pixels = 1LL << 30;
};

/// The command-line form of ErrorHint::Negative, for a tool's HintTable.
inline constexpr const char* kNegativeHint = "; pass --negative zero (set them to 0) or --negative keep";

/// Registers every option of EnvFlags on `app`, bound to `f` (shproject, specular).
void addEnvOptions(CLI::App& app, EnvFlags& f);

/// Checks the values and fills `env` (paths excluded); returns 0 or the exit code of the usage
/// error it reported.
int buildEnvInput(const EnvFlags& f, const Reporter& rep, EnvInputOptions& env);

// One shared option each, for the tools that bind it to their own variable. `name` is the
// option's spelling where a tool needs another one (irradiance's --input-layout: its --layout
// is the output's).

/// --layout: auto or one of the single-image layouts.
CLI::Option* addInputLayoutOption(CLI::App& app, std::string& layout, const std::string& name = "--layout");
/// --latlong-convention: gltf or openexr (default: from the file).
CLI::Option* addConventionOption(CLI::App& app, std::string& convention,
                                 const std::string& name = "--latlong-convention");
/// --nonfinite: error, zero and, where `with_clamp`, clamp.
CLI::Option* addNonfiniteOption(CLI::App& app, std::string& policy, bool with_clamp = true);
/// --negative: keep, zero or error.
CLI::Option* addNegativeOption(CLI::App& app, std::string& policy);
/// --max-pixels: a positive number of pixels (what a tool counts: docs/cli.md#shared-options).
CLI::Option* addMaxPixelsOption(CLI::App& app, long long& max_pixels);
/// --threads: 0 (all cores) to 1024.
CLI::Option* addThreadsOption(CLI::App& app, int& threads);
/// --window and --window-cutoff (a positive number or auto).
void addWindowOptions(CLI::App& app, std::string& window, std::string& cutoff);

/// The policy named by --negative ("keep", "zero", "error"; checked by the option).
NegativePolicy negativePolicy(const std::string& name);

/// The window and cutoff that --window/--window-cutoff ask for: `--window-cutoff auto` (cmgen's
/// spelling) is the automatic cutoff, with --window sinc4 or auto. Errors: InvalidArgument.
struct WindowRequest {
    Window window = Window::None;
    std::optional<double> cutoff;
};
Result<WindowRequest> parseWindowRequest(const std::string& window, const std::string& cutoff);

}  // namespace probe::cli
