// SPDX-License-Identifier: Apache-2.0
// How much a second thread buys on this machine, by the size of the job: the same work (a
// dependent multiply-add chain, no memory traffic, nothing shared) done as 2 x W on one thread,
// or as W on each of two threads (the second one started for the job and joined after it, the
// way a streaming decoder thread is). A process is started per measurement, as in the
// whole-process benchmarks, by bench/two_thread_speedup.sh; this program times one job in
// process and prints "wall_ms".
//   two_thread_speedup ITERATIONS seq|par
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace {

double work(long n) {
    double s = 0, x = 1.0;
    for (long i = 0; i < n; ++i) {
        x = x * 1.0000001 + 1e-9;
        s += x;
    }
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3 || (std::strcmp(argv[2], "seq") != 0 && std::strcmp(argv[2], "par") != 0)) {
        std::fprintf(stderr, "usage: two_thread_speedup ITERATIONS seq|par\n");
        return 1;
    }
    const long n = std::atol(argv[1]);
    const bool par = std::strcmp(argv[2], "par") == 0;
    const auto t0 = std::chrono::steady_clock::now();
    double a = 0, b = 0;
    if (par) {
        std::thread t([&] { a = work(n); });
        b = work(n);
        t.join();
    } else {
        a = work(n);
        b = work(n);
    }
    const auto t1 = std::chrono::steady_clock::now();
    std::printf("%.3f %g\n", std::chrono::duration<double, std::milli>(t1 - t0).count(), a + b);
    return 0;
}
