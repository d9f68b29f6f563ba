// SPDX-License-Identifier: Apache-2.0
// Shared CLI plumbing: exit codes, one-line error reports (plain or --json-errors), warnings,
// the terminal progress bar, and the CLI11 conventions every tool follows.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

/// "TOOL VERSION": what --version prints and the "generator" member of a tool's JSON outputs.
std::string versionString(const std::string& tool);

/// What a tool appends to the message of an Error that carries a hint: the command-line form of
/// the ErrorHint, with its separator ("; pass --layout"). A hint a tool has no option for is
/// absent from its table and adds nothing.
using HintTable = std::map<ErrorHint, std::string>;

/// The escaped form of a name or message (docs/reliability.md#messages): valid UTF-8 is kept, a
/// backslash becomes `\\`, and each byte that is not part of valid UTF-8 or is a control
/// character (U+0000-U+001F, U+007F) becomes `\xNN`. Lossless, always valid UTF-8, one line.
std::string escapeText(std::string_view s);

/// Error/warning reporter of one tool: `TOOL: error: PATH: message` on stderr, or one JSON
/// object {"level","code","tool","path","message"} per line with --json-errors; path and message
/// escaped with escapeText() in both forms.
class Reporter {
public:
    /// The last reporter constructed is the one the out-of-memory and uncaught-exception
    /// handlers of initProcess() report through.
    explicit Reporter(std::string tool, HintTable hints = {});
    ~Reporter();
    Reporter(const Reporter&) = delete;
    Reporter& operator=(const Reporter&) = delete;
    void setJson(bool json) { m_json = json; }
    bool json() const { return m_json; }
    void setQuiet(bool quiet) { m_quiet = quiet; }
    bool quiet() const { return m_quiet; }
    const std::string& tool() const { return m_tool; }

    /// Reports an error and returns its exit code.
    int error(int exit_code, const std::string& path, const std::string& message) const;
    /// Reports a libprobe error: its message with the tool's hint for e.hint appended.
    int error(const Error& e) const { return error(exitCodeFor(e.code), e.path, describe(e)); }
    /// The message of `e` with the tool's hint appended.
    std::string describe(const Error& e) const;
    /// A warning (suppressed by -q).
    void warning(const std::string& path, const std::string& message) const;
    /// A note (suppressed by -q).
    void note(const std::string& path, const std::string& message) const;

private:
    void emit(const char* level, int code, const std::string& path, const std::string& message) const;
    std::string m_tool;
    HintTable m_hints;
    bool m_json = false;
    bool m_quiet = false;
};

/// Process-wide set-up every tool does first: classic locale (reproducible text output),
/// SIGPIPE ignored (a closed pipe is an output error, exit 4), SIGINT/SIGTERM/SIGHUP handlers
/// that remove the output temporaries before the signal ends the process, and last-resort
/// handlers for an allocation failure (a new_handler: one line "out of memory", exit 2, in any
/// thread) and an uncaught exception ("internal error", exit 2); both remove the temporaries
/// (docs/reliability.md#memory).
void initProcess();

/// True when `s` is valid UTF-8.
bool isUtf8(std::string_view s);

/// Refuses (exit 1 through InvalidArgument) a request whose estimated memory exceeds what the
/// process may allocate: the smaller of physical memory and RLIMIT_AS. `what` names the option,
/// e.g. "--size 65536x32768"; the message gives both figures.
Status checkMemory(double bytes, const std::string& what);

/// Bytes readTextInput() reads at most (pipes and devices included).
constexpr size_t kMaxTextInput = size_t(64) << 20;

/// Adds the flags every tool has: -q/--quiet (bound to `quiet`) and --json-errors (which
/// parse() applies to the reporter).
void addCommonFlags(CLI::App& app, bool& quiet);

/// Parses argv with CLI11; on --help/--version returns 0 through `exit_code` and false; on a
/// parse error reports a one-line usage error and sets exit_code = 1. First it applies the
/// conventions of docs/cli.md#shared-options to `app`: the name in `Usage:` is the tool's, every
/// option that takes a value shows its default in --help (the value its variable holds now), and
/// --version (printing versionString()) is the last option of the list. --json-errors anywhere
/// in argv switches `reporter` to JSON first, so that it shapes even the parse errors. The sole
/// argument `--bash-completion` prints the tool's bash completion script (completion.h), exit 0.
bool parse(CLI::App& app, int argc, char** argv, Reporter& reporter, int& exit_code);

/// A progress bar on stderr with the share done and an estimate of the time left, drawn only when
/// stderr is a terminal and not quiet (docs/cli.md#progress). update() may be called as often as
/// the work allows (per row, per tile): it redraws at most every kRedraw, and always when the
/// work is complete. Not thread-safe: call it from one thread, or under a lock.
class Progress {
public:
    static constexpr std::chrono::milliseconds kRedraw{100};

    Progress(const std::string& label, bool quiet);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;
    void update(long long done, long long total);
    void finish();

private:
    std::string m_label;
    bool m_enabled = false;
    bool m_drawn = false;
    std::chrono::steady_clock::time_point m_start, m_last_draw;
    long long m_start_done = -1;  // units done at the first update(), when m_start was taken
    size_t m_width = 0;           // of the last line drawn, for finish()
};

/// JSON text with 2-space indentation where arrays of scalars stay on one line (so an RGB triple
/// or a matrix row reads as one line). Numbers keep nlohmann's round-trip formatting.
std::string prettyJson(const nlohmann::ordered_json& j);

/// Expands `--faces` syntax: "A,B,C,D,E,F" or a pattern with one %s replaced by px nx py ny pz nz.
/// Errors: InvalidArgument.
Result<std::vector<std::string>> expandFaces(const std::string& faces);

/// The outputs of a batch (`--out-dir DIR`, several inputs): DIR/<stem of input><suffix> each, in
/// the order of `inputs`, with DIR created. Two inputs with the same stem are a usage error (their
/// outputs would collide), a folder that cannot be created an output error; returns the exit code
/// (0 = fine) after reporting it.
int batchOutputs(const std::vector<std::string>& inputs, const std::string& dir, const std::string& suffix,
                 const Reporter& rep, std::vector<std::string>& outs);

/// Exactly `count` finite numbers separated by `sep` ("0.3,-1,0.2"), read with std::from_chars
/// (independent of the locale; no spaces, no leading '+'); nullopt otherwise.
std::optional<std::vector<double>> parseNumbers(const std::string& s, char sep, std::size_t count);

/// Reads a whole file or "-" (stdin), pipes and devices included, at most `max_bytes`.
/// Errors: InputUnreadable (missing, a directory, empty: "no input", longer than max_bytes).
Result<std::string> readTextInput(const std::string& path, size_t max_bytes = kMaxTextInput);

}  // namespace probe::cli
