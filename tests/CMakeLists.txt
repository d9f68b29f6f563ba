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
target_link_libraries(probe_unit_tests PRIVATE probe::probe probe_build_tree GTest::gtest_main GTest::gmock
                      probe_warnings OpenEXR::OpenEXR nlohmann_json::nlohmann_json PkgConfig::PROBE_LIBSTB)
target_compile_definitions(probe_unit_tests PRIVATE
  PROBE_PLUGIN_RELATIVE_DIR="${PROBE_PLUGIN_RELATIVE_DIR}"
  PROBE_TEST_DATA_DIR="${PROBE_TEST_DATA_DIR}"
  PROBE_SHARED_DATA_DIR="${PROBE_SHARED_DATA_DIR}"
  PROBE_BUILD_DIR="${CMAKE_BINARY_DIR}")
probe_add_sanitizers(probe_unit_tests)
gtest_discover_tests(probe_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
# Slow exhaustive unit checks, kept DISABLED_ in the unit run and run here (label `slow`).
add_test(NAME specular_oracle_small_roughness
         COMMAND probe_unit_tests --gtest_also_run_disabled_tests --gtest_filter=SpecularSlow.*)
set_tests_properties(specular_oracle_small_roughness PROPERTIES LABELS "unit;slow" TIMEOUT 900)

# plugins (probe_exr, probe_ocio): a test process that links libprobe but neither OpenEXR nor
# OpenColorIO, so that /proc/self/maps shows what the plugins load (probe_unit_tests links OpenEXR).
add_executable(probe_plugin_maps_tests ${CMAKE_SOURCE_DIR}/libprobe/src/image/exr_plugin_maps_test.cpp)
target_include_directories(probe_plugin_maps_tests PRIVATE ${CMAKE_SOURCE_DIR}/libprobe/src)
target_link_libraries(probe_plugin_maps_tests PRIVATE probe::probe probe_build_tree GTest::gtest_main probe_warnings)
target_compile_definitions(probe_plugin_maps_tests PRIVATE PROBE_TEST_DATA_DIR="${PROBE_TEST_DATA_DIR}"
  PROBE_BUILD_DIR="${CMAKE_BINARY_DIR}" PROBE_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
probe_add_sanitizers(probe_plugin_maps_tests)
if(PROBE_BUILD_TOOLS)
  add_dependencies(probe_plugin_maps_tests shproject)
endif()
gtest_discover_tests(probe_plugin_maps_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# CLI tests: run the real tools (exit codes, messages, outputs). Label `cli`.
if(PROBE_BUILD_TOOLS)
  set(cli_sources "")
  foreach(f shproject_cli_test.cpp irradiance_cli_test.cpp shadowbake_cli_test.cpp probeview_cli_test.cpp
            probediff_cli_test.cpp specular_cli_test.cpp sun_cli_test.cpp
            hostile_cli_test.cpp)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/${f})
      list(APPEND cli_sources cli/${f})
    endif()
  endforeach()
  if(cli_sources)
    add_executable(probe_cli_tests ${cli_sources} support/cli_runner.cpp)
    target_include_directories(probe_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${CMAKE_SOURCE_DIR}/libprobe/src)
    target_link_libraries(probe_cli_tests PRIVATE probe::probe GTest::gtest_main probe_warnings
                          OpenEXR::OpenEXR nlohmann_json::nlohmann_json PkgConfig::PROBE_LIBSTB)
    target_compile_definitions(probe_cli_tests PRIVATE
      PROBE_TEST_DATA_DIR="${PROBE_TEST_DATA_DIR}"
      PROBE_SHARED_DATA_DIR="${PROBE_SHARED_DATA_DIR}"
      PROBE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
      PROBE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      PROBE_BUILD_DIR="${CMAKE_BINARY_DIR}")
    add_dependencies(probe_cli_tests shproject)
    if(TARGET irradiance)
      add_dependencies(probe_cli_tests irradiance)
    endif()
    if(TARGET shadowbake)
      add_dependencies(probe_cli_tests shadowbake)
    endif()
    if(TARGET probediff)
      add_dependencies(probe_cli_tests probediff)
    endif()
    if(TARGET specular)
      add_dependencies(probe_cli_tests specular)
    endif()
    gtest_discover_tests(probe_cli_tests PROPERTIES LABELS cli DISCOVERY_TIMEOUT 60)
  endif()
endif()

# probeview: GL-vs-CPU render tests (label `render`), only when probeview is built.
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

# engine profiles (sh_profiles): consumer checks. probe_profile_fixtures writes the GLSL/HLSL
# snippets (compiled as C++ against GLM by probe_profile_snippet_tests) and the fixture of the
# node tests, which run the real three.js / Babylon.js from tests/js (`npm ci` there first; they
# are skipped, not failed, without node or node_modules).
add_executable(probe_profile_fixtures profiles/profile_fixtures.cpp)
target_link_libraries(probe_profile_fixtures PRIVATE probe::probe probe_warnings nlohmann_json::nlohmann_json)
target_include_directories(probe_profile_fixtures PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
set(probe_profile_gen ${CMAKE_CURRENT_BINARY_DIR}/profiles)
add_custom_command(
  OUTPUT ${probe_profile_gen}/probe_irradiance.glsl ${probe_profile_gen}/probe_irradiance.hlsl
  COMMAND ${CMAKE_COMMAND} -E make_directory ${probe_profile_gen}
  COMMAND probe_profile_fixtures --snippets ${probe_profile_gen}
  DEPENDS probe_profile_fixtures VERBATIM)
add_executable(probe_profile_snippet_tests profiles/shader_snippet_test.cpp
               ${probe_profile_gen}/probe_irradiance.glsl ${probe_profile_gen}/probe_irradiance.hlsl)
target_include_directories(probe_profile_snippet_tests PRIVATE ${probe_profile_gen} ${CMAKE_CURRENT_SOURCE_DIR}/profiles
                           ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(probe_profile_snippet_tests PRIVATE probe::probe GTest::gtest_main probe_warnings)
probe_add_sanitizers(probe_profile_snippet_tests)
gtest_discover_tests(probe_profile_snippet_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
add_test(NAME profiles_js_fixture COMMAND probe_profile_fixtures --json ${probe_profile_gen}/fixture.json)
set_tests_properties(profiles_js_fixture PROPERTIES LABELS js FIXTURES_SETUP probe_profile_fixture)
find_program(PROBE_NODE node)
# A node consumer test from tests/js (skipped, not failed, without node or node_modules).
function(probe_add_js_test name script labels env)
  if(PROBE_NODE)
    add_test(NAME ${name} COMMAND ${PROBE_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/js/${script})
  else()
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo "PROBE-SKIP: node not found at configure time")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" SKIP_REGULAR_EXPRESSION "PROBE-SKIP" ENVIRONMENT "${env}")
endfunction()
foreach(js threejs babylon)
  probe_add_js_test(profiles_js_${js} ${js}.test.mjs js PROBE_PROFILE_FIXTURE=${probe_profile_gen}/fixture.json)
  set_tests_properties(profiles_js_${js} PROPERTIES FIXTURES_REQUIRED probe_profile_fixture)
endforeach()
if(TARGET shproject)
  # end to end: the real CLI's threejs/gltf/babylon documents against its own json matrices
  probe_add_js_test(profiles_js_shproject shproject.test.mjs "js;cli"
                    "PROBE_SHPROJECT=$<TARGET_FILE:shproject>;PROBE_SHPROJECT_INPUT=${PROBE_TEST_DATA_DIR}/sky_sun_latlong.exr")
  # docs/profiles.md#engine-mappings: --format threejs/babylon read a lat-long as the engines do
  probe_add_js_test(profiles_js_mapping mapping.test.mjs "js;cli" "PROBE_SHPROJECT=$<TARGET_FILE:shproject>")
  # docs/profiles.md#the-sun: the profiles' sun members read by glTF-Validator, three.js and Babylon.js
  probe_add_js_test(profiles_js_sun sun.test.mjs "js;cli"
                    "PROBE_SHPROJECT=$<TARGET_FILE:shproject>;PROBE_SUN_INPUT=${PROBE_TEST_DATA_DIR}/sky_sun_latlong.hdr")
endif()

if(TARGET specular)
  # KTX2 cubes of the real CLI read by the npm package ktx-parse
  probe_add_js_test(specular_js_ktx2 ktx2.test.mjs "js;cli"
                    "PROBE_SPECULAR=$<TARGET_FILE:specular>;PROBE_SPECULAR_INPUT=${PROBE_TEST_DATA_DIR}/sky_sun_latlong.exr;PROBE_SPECULAR_FURNACE=${PROBE_TEST_DATA_DIR}/furnace_latlong.exr")
endif()
if(TARGET specular AND TARGET shproject)
  # glTF EXT_lights_image_based and Babylon .env of the real CLI: schema, glTF-Validator, Babylon.js
  probe_add_js_test(specular_js_ibl ibl.test.mjs "js;cli"
                    "PROBE_SPECULAR=$<TARGET_FILE:specular>;PROBE_SHPROJECT=$<TARGET_FILE:shproject>;PROBE_SPECULAR_INPUT=${PROBE_TEST_DATA_DIR}/studio_latlong.exr;PROBE_GLTF_SCENE=${PROBE_TEST_DATA_DIR}/ground_box_sun.gltf")
endif()

# data_samples: contents against the README's closed forms, and byte-for-byte reproducibility.
if(PROBE_BUILD_TOOLS AND TARGET probe_make_samples)
  add_executable(probe_samples_tests samples/samples_test.cpp support/cli_runner.cpp)
  target_include_directories(probe_samples_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(probe_samples_tests PRIVATE probe::probe GTest::gtest_main probe_warnings
                        OpenEXR::OpenEXR nlohmann_json::nlohmann_json PkgConfig::PROBE_LIBSTB)
  if(TARGET shproject)
    add_dependencies(probe_samples_tests shproject)
  endif()
  if(TARGET TinyGLTF::TinyGLTF)
    target_link_libraries(probe_samples_tests PRIVATE TinyGLTF::TinyGLTF)
    target_compile_definitions(probe_samples_tests PRIVATE PROBE_HAVE_TINYGLTF=1)
  endif()
  target_compile_definitions(probe_samples_tests PRIVATE PROBE_TEST_DATA_DIR="${PROBE_TEST_DATA_DIR}"
                             PROBE_BIN_DIR="${CMAKE_BINARY_DIR}/bin" PROBE_BUILD_DIR="${CMAKE_BINARY_DIR}")
  probe_add_sanitizers(probe_samples_tests)
  gtest_discover_tests(probe_samples_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  add_test(NAME data_samples_reproducible
           COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:probe_make_samples>
                   -DSAMPLES=${PROBE_TEST_DATA_DIR} -DSCRATCH=${CMAKE_CURRENT_BINARY_DIR}/data_samples_regen
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/samples/check_samples.cmake)
  set_tests_properties(data_samples_reproducible PROPERTIES LABELS "cli;slow" TIMEOUT 600)
endif()

# The module rule of docs/architecture.md#the-dependency-rule, checked on the sources.
find_package(Python3 COMPONENTS Interpreter)

if(PROBE_INSTALL AND PROBE_BUILD_TOOLS AND TARGET shadowbake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/install/install_tests.cmake)
endif()
if(Python3_Interpreter_FOUND)
  add_test(NAME ArchitectureModuleRule
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_modules.py ${CMAKE_SOURCE_DIR})
  set_tests_properties(ArchitectureModuleRule PROPERTIES LABELS lint)
endif()

# Formatting: every C++ file as the committed .clang-format has it.
find_program(PROBE_CLANG_FORMAT NAMES clang-format clang-format-14)
if(PROBE_CLANG_FORMAT)
  add_test(NAME FormatCheck COMMAND ${CMAKE_SOURCE_DIR}/scripts/check_format.sh ${PROBE_CLANG_FORMAT})
  set_tests_properties(FormatCheck PROPERTIES LABELS lint)
endif()

# No function of libprobe/ or tools/ over 120 lines (docs/architecture.md#code-size): clang-tidy's
# readability-function-size on every translation unit of this build (labels lint, slow: minutes).
find_program(PROBE_CLANG_TIDY NAMES clang-tidy clang-tidy-14)
if(PROBE_CLANG_TIDY AND CMAKE_EXPORT_COMPILE_COMMANDS)
  add_test(NAME FunctionSizeCheck
           COMMAND ${CMAKE_SOURCE_DIR}/scripts/check_function_size.sh ${CMAKE_BINARY_DIR} ${PROBE_CLANG_TIDY})
  set_tests_properties(FunctionSizeCheck PROPERTIES LABELS "lint;slow" TIMEOUT 1800)
endif()

# The bounded CLI mutation sweep of docs/reliability.md#how-it-is-tested (label slow).
if(Python3_Interpreter_FOUND AND TARGET shproject AND TARGET irradiance AND TARGET shadowbake)
  add_test(NAME cli_mutation_sweep
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/reliability/cli_mutation_sweep.py
                   ${CMAKE_BINARY_DIR}/bin ${PROBE_TEST_DATA_DIR} ${CMAKE_BINARY_DIR}/test_scratch/mutation_sweep)
  set_tests_properties(cli_mutation_sweep PROPERTIES LABELS "cli;slow" TIMEOUT 3600)
endif()

# The shared command-line language (docs/cli.md): help entries, defaults, values and messages
# across the tools; --negative on crafted maps; progress bars under a pseudo-terminal. Label cli.
if(Python3_Interpreter_FOUND AND TARGET shproject AND TARGET irradiance AND TARGET shadowbake AND TARGET specular)
  add_test(NAME cli_help_consistency
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/help_consistency_test.py ${CMAKE_BINARY_DIR}/bin
                   ${CMAKE_BINARY_DIR}/test_scratch/help_consistency)
  add_test(NAME cli_negative_pixels
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/negative_test.py ${CMAKE_BINARY_DIR}/bin
                   ${CMAKE_BINARY_DIR}/test_scratch/negative_pixels)
  add_test(NAME cli_progress_pty
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/progress_pty_test.py ${CMAKE_BINARY_DIR}/bin
                   ${PROBE_TEST_DATA_DIR} ${CMAKE_BINARY_DIR}/test_scratch/progress_pty)
  set_tests_properties(cli_help_consistency cli_negative_pixels PROPERTIES LABELS cli TIMEOUT 120)
  set_tests_properties(cli_progress_pty PROPERTIES LABELS cli TIMEOUT 600)
endif()
