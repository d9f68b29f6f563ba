# SPDX-License-Identifier: Apache-2.0
# Fuzz targets: the image readers (docs/image_io.md, "Fuzzing"), the EXR path with its header
# bounds and the shproject JSON reader (docs/image_io.md#fuzzing), the glTF loader through
# shadow baking and the depfile writer (docs/shadowbake.md#fuzzing); bounded runs of all of them
# in CI by scripts/fuzz.sh (docs/reliability.md#fuzzing). For each target NAME:
#  - probe_fuzz_NAME_replay (always, with the tests): the fuzz target with a plain main() that
#    replays fuzz/corpus/NAME through it; ctest `fuzz_replay_NAME`, label unit.
#  - probe_fuzz_NAME (-DPROBE_FUZZ=ON, clang only): the libFuzzer binary, ASan + UBSan.

if(PROBE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PROBE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
  endif()
  # Coverage instrumentation for the library code under test.
  target_compile_options(probe PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  target_link_options(probe INTERFACE -fsanitize=address,undefined)
  # The EXR reader lives in the probe_exr plugin (loaded by libprobe on the first EXR input).
  target_compile_options(probe_exr PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  target_link_options(probe_exr PRIVATE -fsanitize=address,undefined)
endif()

#   probe_add_fuzz_target(NAME SOURCE [MORE_SOURCES...])
function(probe_add_fuzz_target name source)
  add_executable(probe_fuzz_${name}_replay ${source} ${ARGN} replay_main.cpp)
  target_link_libraries(probe_fuzz_${name}_replay PRIVATE probe::probe probe_warnings)
  probe_add_sanitizers(probe_fuzz_${name}_replay)
  if(PROBE_BUILD_TESTS)
    add_test(NAME fuzz_replay_${name}
             COMMAND probe_fuzz_${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS unit)
  endif()
  if(PROBE_FUZZ)
    add_executable(probe_fuzz_${name} ${source} ${ARGN})
    target_link_libraries(probe_fuzz_${name} PRIVATE probe::probe probe_warnings)
    target_compile_options(probe_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
    target_link_options(probe_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endif()
endfunction()

probe_add_fuzz_target(image image_fuzzer.cpp)
probe_add_fuzz_target(gltf gltf_fuzzer.cpp)
probe_add_fuzz_target(exr exr_fuzzer.cpp)
probe_add_fuzz_target(shjson shjson_fuzzer.cpp)
# the depfile writer of the tools (tools/common/depfile.cpp, which needs nothing but the standard library)
probe_add_fuzz_target(depfile depfile_fuzzer.cpp ${PROJECT_SOURCE_DIR}/tools/common/depfile.cpp)
foreach(t probe_fuzz_depfile_replay probe_fuzz_depfile)
  if(TARGET ${t})
    target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/tools/common)
  endif()
endforeach()
