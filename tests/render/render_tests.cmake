# SPDX-License-Identifier: Apache-2.0
# probeview: GL-vs-CPU render tests, ctest label `render`. Included from
# tests/CMakeLists.txt only when probeview is built (PROBE_WITH_OSMESA), so without OSMesa
# these tests do not exist and the CLI tests of probeview skip.
set(_render_sources "")
foreach(f probeview_render_test.cpp)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/${f})
    list(APPEND _render_sources ${CMAKE_CURRENT_LIST_DIR}/${f})
  endif()
endforeach()
add_executable(probeview_render_tests ${_render_sources} ${CMAKE_CURRENT_LIST_DIR}/../support/cli_runner.cpp)
target_include_directories(probeview_render_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../support)
target_link_libraries(probeview_render_tests PRIVATE probeview_core probe::probe GTest::gtest_main probe_warnings
                      OpenEXR::OpenEXR nlohmann_json::nlohmann_json)
target_compile_definitions(probeview_render_tests PRIVATE
  PROBE_TEST_DATA_DIR="${PROBE_TEST_DATA_DIR}"
  PROBE_SHARED_DATA_DIR="${PROBE_SHARED_DATA_DIR}"
  PROBE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  PROBE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  PROBE_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(probeview_render_tests probeview)
# The sheet and IBL tests make their inputs with the real tools.
foreach(_t shproject irradiance specular)
  if(TARGET ${_t})
    add_dependencies(probeview_render_tests ${_t})
  endif()
endforeach()
# llvmpipe with a fixed thread count: reproducible rasterisation and fair sharing of 2 cores.
gtest_discover_tests(probeview_render_tests PROPERTIES LABELS render ENVIRONMENT "LP_NUM_THREADS=2"
                     DISCOVERY_TIMEOUT 60)
