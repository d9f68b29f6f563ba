# SPDX-License-Identifier: Apache-2.0
# Benchmarks (not tests): Google Benchmark programs plus scripts for whole-process timings.
# Results and the commands that produced them: docs/performance.md.

# SH projection and decoding
add_executable(sh_bench sh_bench.cpp)
target_link_libraries(sh_bench PRIVATE probe::probe benchmark::benchmark probe_warnings)
add_executable(sh_leakage sh_leakage.cpp)
target_link_libraries(sh_leakage PRIVATE probe::probe probe_warnings)

# irradiance
add_executable(irradiance_bench irradiance_bench.cpp)
target_link_libraries(irradiance_bench PRIVATE probe::probe benchmark::benchmark probe_warnings)

# probeview: GL render and light-depth timings (needs OSMesa)
if(TARGET probeview_core)
  add_executable(probeview_bench probeview_bench.cpp)
  target_link_libraries(probeview_bench PRIVATE probeview_core probe::probe benchmark::benchmark probe_warnings)
  target_compile_definitions(probeview_bench PRIVATE PROBE_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/data_samples"
                             PROBE_SHARED_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")
endif()

# shadowbake: one depth pass, wall time / triangles per second / peak RSS
add_executable(shadow_bench shadow_bench.cpp)
target_link_libraries(shadow_bench PRIVATE probe::probe probe_warnings)

# The decode floors of bench/shproject_time.sh: processes that only decode (docs/performance.md).
add_executable(decode_floor_exr decode_floor_exr.cpp)
target_link_libraries(decode_floor_exr PRIVATE OpenEXR::OpenEXR probe_warnings)
# The .hdr floor links libprobe (static: only the reader's objects are pulled in), so that it
# runs the very object code shproject runs (a separately compiled copy was up to 10% slower).
add_executable(decode_floor_hdr decode_floor_hdr.cpp)
target_include_directories(decode_floor_hdr PRIVATE ${CMAKE_SOURCE_DIR}/libprobe/src)
target_link_libraries(decode_floor_hdr PRIVATE probe::probe probe_warnings)

# What a second thread buys on this machine by job size (docs/performance.md).
add_executable(two_thread_speedup two_thread_speedup.cpp)
target_link_libraries(two_thread_speedup PRIVATE Threads::Threads probe_warnings)

# What each OpenEXR compression costs on shadow maps (docs/shadowbake.md#compression).
add_executable(exr_compression exr_compression.cpp)
target_link_libraries(exr_compression PRIVATE OpenEXR::OpenEXR probe_warnings)

# Dense glTF scenes (height fields, many small random triangles) for the rasteriser against
# llvmpipe (docs/performance.md#shadowbake-against-llvmpipe); written to a scratch folder.
add_executable(dense_scene dense_scene.cpp)
target_link_libraries(dense_scene PRIVATE probe_warnings)
