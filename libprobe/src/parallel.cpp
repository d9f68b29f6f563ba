// SPDX-License-Identifier: Apache-2.0
#include <probe/parallel.h>

#include <algorithm>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace probe {

int resolvedThreads(const ExecOptions& exec) {
    if (exec.threads > 0) return exec.threads;
    unsigned n = std::thread::hardware_concurrency();
    return n > 0 ? int(n) : 1;
}

void parallelFor(const ExecOptions& exec, long long n, const std::function<void(long long)>& body) {
    if (n <= 0) return;
    // More workers than cores buys nothing (and oneTBB warns about it); results do not depend on
    // the count, so the request is capped at the hardware concurrency.
    const int hw = int(std::max(1u, std::thread::hardware_concurrency()));
    const int threads = std::min(resolvedThreads(exec), hw);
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
