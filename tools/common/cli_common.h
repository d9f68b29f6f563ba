// SPDX-License-Identifier: Apache-2.0
// Shared CLI plumbing: exit codes, one-line error reports (plain or --json-errors), warnings,
// the terminal progress bar, and the CLI11 conventions every tool follows.
#pragma once

#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <probe/error.h>

namespace probe::cli {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 1;
constexpr int kExitInput = 2;
constexpr int kExitNotBuilt = 3;
constexpr int kExitOutput = 4;
/// probediff: the inputs were compared and differ beyond the tolerances (docs/probediff.md#exit-codes).
constexpr int kExitDiffers = 5;

/// Error/warning reporter of one tool: `TOOL: error: PATH: message` on stderr, or one JSON
/// object {"tool","code","path","message"} per line with --json-errors.
class Reporter {
public:
    explicit Reporter(std::string tool) : m_tool(std::move(tool)) {}
    void setJson(bool json) { m_json = json; }
    void setQuiet(bool quiet) { m_quiet = quiet; }
    bool quiet() const { return m_quiet; }
    const std::string& tool() const { return m_tool; }

    /// Reports an error and returns its exit code.
    int error(int exit_code, const std::string& path, const std::string& message) const;
    int error(const Error& e) const { return error(exitCodeFor(e.code), e.path, e.message); }
    /// A warning (suppressed by -q).
    void warning(const std::string& path, const std::string& message) const;
    /// A note (suppressed by -q).
    void note(const std::string& path, const std::string& message) const;

private:
    std::string m_tool;
    bool m_json = false;
    bool m_quiet = false;
};

/// Process-wide set-up every tool does first: classic locale (reproducible text output).
void initProcess();

/// Adds the flags every tool has: -q/--quiet (bound to `quiet`) and --json-errors (which
/// parse() applies to the reporter).
void addCommonFlags(CLI::App& app, bool& quiet);

/// Parses argv with CLI11; on --help/--version returns 0 through `exit_code` and false; on a
/// parse error reports a one-line usage error and sets exit_code = 1. --json-errors anywhere
/// in argv switches `reporter` to JSON first, so that it shapes even the parse errors. The sole
/// argument `--bash-completion` prints the tool's bash completion script (completion.h), exit 0.
bool parse(CLI::App& app, int argc, char** argv, Reporter& reporter, int& exit_code);

/// A progress bar on stderr, drawn only when stderr is a terminal and not quiet.
class Progress {
public:
    Progress(const std::string& label, bool quiet);
    ~Progress();
    void update(long long done, long long total);
    void finish();

private:
    std::string m_label;
    bool m_enabled = false;
    int m_last = -1;
};

/// JSON text with 2-space indentation where arrays of scalars stay on one line (so an RGB triple
/// or a matrix row reads as one line). Numbers keep nlohmann's round-trip formatting.
std::string prettyJson(const nlohmann::ordered_json& j);

/// Reads a whole file or "-" (stdin). Errors: InputUnreadable.
Result<std::string> readTextInput(const std::string& path);

}  // namespace probe::cli
