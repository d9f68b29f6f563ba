// SPDX-License-Identifier: Apache-2.0
#include <probe/parallel.h>

#include <algorithm>
#include <thread>

#include "core/parallel_plugin.h"

namespace probe {

namespace detail {

namespace {

CppPluginLoader<ParallelApi> g_tbb(kTbbPluginName, "probe_tbb_abi_version", "probe_tbb_api", PROBE_TBB_ABI_VERSION,
                                   "probe_tbb");

}  // namespace

const ParallelApi* tbbApi() { return g_tbb.get().api; }

std::string tbbPluginFailure() { return g_tbb.get().failure; }

bool tbbPluginLoaded() { return g_tbb.loaded(); }

}  // namespace detail

namespace {

// The hardware thread count, asked once per process (glibc reads /sys/devices/system/cpu/online
// on every std::thread::hardware_concurrency() call).
int hardwareThreads() {
    static const int n = int(std::max(1u, std::thread::hardware_concurrency()));
    return n;
}

}  // namespace

int resolvedThreads(const ExecOptions& exec) { return exec.threads > 0 ? exec.threads : hardwareThreads(); }

void parallelFor(const ExecOptions& exec, long long n, const std::function<void(long long)>& body) {
    if (n <= 0) return;
    // More workers than cores buys nothing (and oneTBB warns about it); results do not depend on
    // the count, so the request is capped at the hardware concurrency.
    const int threads = std::min(resolvedThreads(exec), hardwareThreads());
    // The worker pool lives in the probe_tbb plugin, loaded here on first use. Without it (not
    // installed beside the tools) the items run on the calling thread: the same results, since
    // no result depends on the thread count, only slower (docs/build.md#plugins).
    const detail::ParallelApi* api = threads > 1 && n > 1 ? detail::tbbApi() : nullptr;
    if (!api) {
        for (long long i = 0; i < n; ++i) body(i);
        return;
    }
    api->parallel_for(threads, n, body);
}

}  // namespace probe
