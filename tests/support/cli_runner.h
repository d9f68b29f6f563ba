// SPDX-License-Identifier: Apache-2.0
// Test helper: run a command line through /bin/sh and capture exit code, stdout and stderr.
#pragma once

#include <string>

namespace probe::test {

struct RunResult {
    int exit_code = -1;
    std::string out;
    std::string err;
};

/// Runs `cmd` with /bin/sh -c; `stdin_text` (if not empty) is fed on standard input.
RunResult run(const std::string& cmd, const std::string& stdin_text = {});

/// Path of a built tool (PROBE_BIN_DIR/name).
std::string tool(const std::string& name);

/// A fresh empty directory under the build tree for one test.
std::string scratchDir(const std::string& name);

/// The number of entries in a directory.
int countFiles(const std::string& dir);

/// Whole file content ("" when missing).
std::string slurp(const std::string& path);

/// Number of lines in s (a trailing newline does not start a new line).
int lineCount(const std::string& s);

}  // namespace probe::test
