# SPDX-License-Identifier: Apache-2.0
# Benchmarks (not tests): Google Benchmark programs plus scripts for whole-process timings.
# Results and the commands that produced them: docs/performance.md.

# SH projection and decoding (issue 2)
add_executable(sh_bench sh_bench.cpp)
target_link_libraries(sh_bench PRIVATE probe::probe benchmark::benchmark probe_warnings)
add_executable(sh_leakage sh_leakage.cpp)
target_link_libraries(sh_leakage PRIVATE probe::probe probe_warnings)

# irradiance (issue 3)
add_executable(irradiance_bench irradiance_bench.cpp)
target_link_libraries(irradiance_bench PRIVATE probe::probe benchmark::benchmark probe_warnings)
