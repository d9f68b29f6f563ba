// SPDX-License-Identifier: Apache-2.0
// Private: the seam between libprobe (parallel.cpp) and the oneTBB plugin `probe_tbb`
// (tbb_plugin.cpp, the only libprobe file that includes oneTBB).
//
// probe_tbb.so is a MODULE linking oneTBB; libprobe dlopen()s it (plugin_loader.h) the first
// time parallelFor() has more than one thread and more than one item, so that a process that
// never runs anything in parallel (shproject on a small .hdr, --threads 1, --version) does not
// map libtbb at start-up (≈0.4 ms per process on the project's VM, docs/performance.md).
//
// The seam is C++ (a std::function crosses it), guarded like probe_exr's by the ABI version
// (`probe_tbb_abi_version()` == PROBE_TBB_ABI_VERSION) and ParallelApi::build_id ==
// kPluginBuildId. The plugin is never unloaded.
#pragma once

#include <functional>
#include <string>

#include "core/plugin_loader.h"

/// Bumped whenever ParallelApi changes.
#define PROBE_TBB_ABI_VERSION 1

namespace probe::detail {

/// The plugin's file name.
constexpr const char* kTbbPluginName = "probe_tbb.so";

/// The plugin's functions.
struct ParallelApi {
    int abi_version;       ///< PROBE_TBB_ABI_VERSION of the plugin
    const char* build_id;  ///< kPluginBuildId of the plugin
    /// Runs body(i) for i in [0, n) in a oneTBB task arena of `threads` threads (>= 2), one
    /// item per task at the finest; returns when all are done.
    void (*parallel_for)(int threads, long long n, const std::function<void(long long)>& body);
};

/// The plugin's entry points (extern "C", default visibility).
extern "C" {
typedef int (*ProbeTbbAbiVersionFn)(void);
typedef const ParallelApi* (*ProbeTbbApiFn)(void);
}

/// Loads the plugin if needed; nullptr when it cannot be loaded (then tbbPluginFailure() says why).
const ParallelApi* tbbApi();
/// What was searched and why nothing loaded ("" once loaded); loads the plugin if needed.
std::string tbbPluginFailure();
/// True once the plugin has been loaded into this process.
bool tbbPluginLoaded();

}  // namespace probe::detail
