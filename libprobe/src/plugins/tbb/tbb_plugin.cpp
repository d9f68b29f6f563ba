// SPDX-License-Identifier: Apache-2.0
// The oneTBB plugin probe_tbb.so (parallel_plugin.h): parallelFor's worker pool.
#include "core/parallel_plugin.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace probe::detail {

namespace {

void parallelForImpl(int threads, long long n, const std::function<void(long long)>& body) {
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<long long>(0, n, 1), [&](const tbb::blocked_range<long long>& r) {
            for (long long i = r.begin(); i != r.end(); ++i) body(i);
        });
    });
}

constexpr ParallelApi kApi{PROBE_TBB_ABI_VERSION, kPluginBuildId, parallelForImpl};

}  // namespace

}  // namespace probe::detail

extern "C" {

__attribute__((visibility("default"))) int probe_tbb_abi_version(void) { return PROBE_TBB_ABI_VERSION; }

__attribute__((visibility("default"))) const probe::detail::ParallelApi* probe_tbb_api(void) {
    return &probe::detail::kApi;
}
}
