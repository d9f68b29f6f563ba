// SPDX-License-Identifier: Apache-2.0
#include <probe/parallel.h>

#include <algorithm>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace probe {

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
    if (threads == 1 || n == 1) {
        for (long long i = 0; i < n; ++i) body(i);
        return;
    }
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<long long>(0, n, 1), [&](const tbb::blocked_range<long long>& r) {
            for (long long i = r.begin(); i != r.end(); ++i) body(i);
        });
    });
}

}  // namespace probe
