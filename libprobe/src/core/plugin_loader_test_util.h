// SPDX-License-Identifier: Apache-2.0
// Test helpers for the on-demand plugins: which shared libraries this process maps, and running
// one test of this binary again in a fresh process (when another test already loaded a plugin).
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace probe::test {

/// True when a line of /proc/self/maps names a file containing `library` ("libOpenImageIO").
inline bool mapsLibrary(const std::string& library) {
    std::ifstream maps("/proc/self/maps");
    std::string line;
    while (std::getline(maps, line))
        if (line.find(library) != std::string::npos) return true;
    return false;
}

/// Runs this test binary again with `--gtest_filter=<filter>`; returns its exit status (-1 when
/// it could not be run or did not exit normally).
inline int runSelf(const std::string& filter) {
    const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
    std::string arg = "--gtest_filter=" + filter;
    char* argv[] = {const_cast<char*>(exe.c_str()), arg.data(), nullptr};
    pid_t pid = 0;
    if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv, environ) != 0) return -1;
    int status = 0;
    if (waitpid(pid, &status, 0) != pid) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace probe::test
