// SPDX-License-Identifier: Apache-2.0
// The environment-input options every tool that reads environment maps shares (docs/shproject.md
// describes them): inputs or --faces, layout and lat-long convention, frame adjustments, colour,
// the non-finite policy, --max-pixels, --channels and --threads.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <probe/env_input.h>

#include "cli_common.h"

namespace probe::cli {

struct EnvFlags {
    std::vector<std::string> inputs;
    std::string faces, layout = "auto", convention, up = "y", rotate, colorspace, working_space = "lin_rec709";
    std::string nonfinite = "error", channels;
    double rotate_y = 0.0, clamp = 0.0;
    bool flip_x = false;
    int threads = 0;
    long long max_pixels = 1LL << 30;
};

/// Registers the options on `app`, bound to `f`.
void addEnvOptions(CLI::App& app, EnvFlags& f);

/// Checks the values and fills `env` (paths excluded); returns 0 or the exit code of the usage
/// error it reported.
int buildEnvInput(const EnvFlags& f, const Reporter& rep, EnvInputOptions& env);

}  // namespace probe::cli
