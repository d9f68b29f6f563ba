// SPDX-License-Identifier: Apache-2.0
#include "cli_runner.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

namespace probe::test {

namespace fs = std::filesystem;

RunResult run(const std::string& cmd, const std::string& stdin_text) {
    static int counter = 0;
    fs::path dir = fs::path(PROBE_BUILD_DIR) / "test_scratch" / ("run_" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::string base = (dir / std::to_string(counter++)).string();
    std::string in = base + ".in", out = base + ".out", err = base + ".err";
    {
        std::ofstream f(in, std::ios::binary);
        f << stdin_text;
    }
    std::string full = "( " + cmd + " ) <'" + in + "' >'" + out + "' 2>'" + err + "'";
    int status = std::system(full.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(in);
    fs::remove(out);
    fs::remove(err);
    return r;
}

std::string tool(const std::string& name) { return std::string(PROBE_BIN_DIR) + "/" + name; }

std::string scratchDir(const std::string& name) {
    // ctest runs each test case as its own process, two at a time: a folder per fixture would be
    // shared (and removed) by concurrent cases, so the folder is per process.
    fs::path dir = fs::path(PROBE_BUILD_DIR) / "test_scratch" / (name + "_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

int countFiles(const std::string& dir) {
    int n = 0;
    for ([[maybe_unused]] auto& e : fs::directory_iterator(dir)) ++n;
    return n;
}

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return {};
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

int lineCount(const std::string& s) {
    int n = 0;
    for (char c : s) n += c == '\n';
    if (!s.empty() && s.back() != '\n') ++n;
    return n;
}

}  // namespace probe::test
