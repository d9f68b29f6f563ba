# SPDX-License-Identifier: Apache-2.0
# Fuzzing the image readers (docs/image_io.md, "Fuzzing") and the glTF loader through shadow
# baking (docs/shadowbake.md#fuzzing); probe_fuzz_gltf_replay / probe_fuzz_gltf likewise.
#  - probe_fuzz_image_replay (always, with the tests): the fuzz target with a plain main() that
#    replays fuzz/corpus/image through it; ctest `fuzz_replay_image`, label unit.
#  - probe_fuzz_image (-DPROBE_FUZZ=ON, clang only): the libFuzzer binary, ASan + UBSan.

add_executable(probe_fuzz_image_replay image_fuzzer.cpp replay_main.cpp)
target_link_libraries(probe_fuzz_image_replay PRIVATE probe::probe probe_warnings)
probe_add_sanitizers(probe_fuzz_image_replay)
if(PROBE_BUILD_TESTS)
  add_test(NAME fuzz_replay_image
           COMMAND probe_fuzz_image_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/image)
  set_tests_properties(fuzz_replay_image PROPERTIES LABELS unit)
endif()
add_executable(probe_fuzz_gltf_replay gltf_fuzzer.cpp replay_main.cpp)
target_link_libraries(probe_fuzz_gltf_replay PRIVATE probe::probe probe_warnings)
probe_add_sanitizers(probe_fuzz_gltf_replay)
if(PROBE_BUILD_TESTS)
  add_test(NAME fuzz_replay_gltf
           COMMAND probe_fuzz_gltf_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/gltf)
  set_tests_properties(fuzz_replay_gltf PROPERTIES LABELS unit)
endif()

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
  add_executable(probe_fuzz_image image_fuzzer.cpp)
  target_link_libraries(probe_fuzz_image PRIVATE probe::probe probe_warnings)
  target_compile_options(probe_fuzz_image PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(probe_fuzz_image PRIVATE -fsanitize=fuzzer,address,undefined)
  add_executable(probe_fuzz_gltf gltf_fuzzer.cpp)
  target_link_libraries(probe_fuzz_gltf PRIVATE probe::probe probe_warnings)
  target_compile_options(probe_fuzz_gltf PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(probe_fuzz_gltf PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
