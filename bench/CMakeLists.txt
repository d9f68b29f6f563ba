# SPDX-License-Identifier: Apache-2.0

# irradiance (issue 3)
add_executable(irradiance_bench irradiance_bench.cpp)
target_link_libraries(irradiance_bench PRIVATE probe::probe benchmark::benchmark probe_warnings)
