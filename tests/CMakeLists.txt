# SPDX-License-Identifier: Apache-2.0
include(GoogleTest)

set(PROBE_TEST_DATA_DIR "${CMAKE_SOURCE_DIR}/data_samples")
set(PROBE_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Third-party test data (tests using it skip when it is absent)")

# One GoogleTest binary with every libprobe unit test (label `unit`; the ASan/UBSan CI job runs it).
set(unit_sources "")
foreach(f IN LISTS PROBE_UNIT_TEST_SOURCES)
  if(EXISTS ${f})
    list(APPEND unit_sources ${f})
  endif()
endforeach()
add_executable(probe_unit_tests ${unit_sources})
target_include_directories(probe_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/libprobe/src ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(probe_unit_tests PRIVATE probe::probe GTest::gtest_main GTest::gmock probe_warnings
                      OpenEXR::OpenEXR nlohmann_json::nlohmann_json)
target_compile_definitions(probe_unit_tests PRIVATE
  PROBE_TEST_DATA_DIR="${PROBE_TEST_DATA_DIR}"
  PROBE_SHARED_DATA_DIR="${PROBE_SHARED_DATA_DIR}"
  PROBE_BUILD_DIR="${CMAKE_BINARY_DIR}")
probe_add_sanitizers(probe_unit_tests)
gtest_discover_tests(probe_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# CLI tests: run the real tools (exit codes, messages, outputs). Label `cli`.
if(PROBE_BUILD_TOOLS)
  set(cli_sources "")
  foreach(f shproject_cli_test.cpp irradiance_cli_test.cpp shadowbake_cli_test.cpp probeview_cli_test.cpp)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/${f})
      list(APPEND cli_sources cli/${f})
    endif()
  endforeach()
  if(cli_sources)
    add_executable(probe_cli_tests ${cli_sources} support/cli_runner.cpp)
    target_include_directories(probe_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${CMAKE_SOURCE_DIR}/libprobe/src)
    target_link_libraries(probe_cli_tests PRIVATE probe::probe GTest::gtest_main probe_warnings
                          OpenEXR::OpenEXR nlohmann_json::nlohmann_json)
    target_compile_definitions(probe_cli_tests PRIVATE
      PROBE_TEST_DATA_DIR="${PROBE_TEST_DATA_DIR}"
      PROBE_SHARED_DATA_DIR="${PROBE_SHARED_DATA_DIR}"
      PROBE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
      PROBE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      PROBE_BUILD_DIR="${CMAKE_BINARY_DIR}")
    add_dependencies(probe_cli_tests shproject)
    gtest_discover_tests(probe_cli_tests PROPERTIES LABELS cli DISCOVERY_TIMEOUT 60)
  endif()
endif()

# probeview (issue 5): GL-vs-CPU render tests (label `render`), only when probeview is built.
if(TARGET probeview_core)
  include(${CMAKE_CURRENT_SOURCE_DIR}/render/render_tests.cmake)
  if(TARGET probe_cli_tests)
    add_dependencies(probe_cli_tests probeview)
  endif()
endif()

# colour: the committed built-in OCIO config must pass ociocheck (opencolorio-tools).
find_program(PROBE_OCIOCHECK ociocheck)
if(PROBE_OCIOCHECK)
  add_test(NAME ociocheck_builtin_config
           COMMAND ${PROBE_OCIOCHECK} --iconfig ${CMAKE_SOURCE_DIR}/tests/ocio/config.ocio)
  set_tests_properties(ociocheck_builtin_config PROPERTIES LABELS unit
                       FAIL_REGULAR_EXPRESSION "ERROR|WARNING|failed")
endif()
