// SPDX-License-Identifier: Apache-2.0
// Execution options shared by every algorithm: thread count and progress reporting.
#pragma once

#include <functional>

namespace probe {

/// How an algorithm may use the machine. Results never depend on `threads`: every
/// reduction is done over fixed blocks in a fixed order.
struct ExecOptions {
    int threads = 0;  ///< 0 = all hardware threads
    /// Optional progress callback, called from the calling thread with done/total units.
    std::function<void(long long done, long long total)> progress;
};

/// Number of worker threads `exec` asks for (resolves 0 to the hardware count).
int resolvedThreads(const ExecOptions& exec);

/// Runs body(i) for i in [0, n) on up to resolvedThreads(exec) threads (oneTBB task arena).
/// The caller must make body's effects independent of the execution order.
void parallelFor(const ExecOptions& exec, long long n, const std::function<void(long long)>& body);

}  // namespace probe
