# SPDX-License-Identifier: Apache-2.0
# Install, package, man page, completion and depfile tests (label `install`; docs/build.md#install).
# install_relocate installs the build into a temporary prefix, moves it and runs the tools; the
# consumer tests build tests/consumer/ against that prefix (fixture probe_install), with Ninja and
# with Unix Makefiles. They use what the build made and rebuild nothing of probe.
set(_inst ${CMAKE_CURRENT_SOURCE_DIR}/install)
set(_work ${CMAKE_BINARY_DIR}/install_tests)
add_test(NAME install_relocate
         COMMAND bash ${_inst}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${_work}/relocate)
set_tests_properties(install_relocate PROPERTIES LABELS install FIXTURES_SETUP probe_install TIMEOUT 300)
find_program(PROBE_NINJA ninja)
find_program(PROBE_MAKE make)
if(Python3_Interpreter_FOUND)
  foreach(gen Ninja "Unix Makefiles")
    string(REGEX REPLACE "[^A-Za-z]" "_" _g "${gen}")
    add_test(NAME install_consumer_${_g}
             COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tests/consumer/run_consumer.py
                     ${_work}/relocate/prefix ${PROBE_TEST_DATA_DIR} ${CMAKE_SOURCE_DIR}/tests/consumer
                     ${_work}/consumer_${_g} ${gen})
    set_tests_properties(install_consumer_${_g} PROPERTIES LABELS install FIXTURES_REQUIRED probe_install
                         TIMEOUT 300)
  endforeach()
  add_test(NAME install_man_pages
           COMMAND Python3::Interpreter ${_inst}/man_test.py ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}/docs/man
                   ${CMAKE_BINARY_DIR}/share/man/man1 ${PROBE_INSTALLED_TOOLS})
  set_tests_properties(install_man_pages PROPERTIES LABELS install)
  add_test(NAME depfile_hostile_names
           COMMAND Python3::Interpreter ${_inst}/depfile_test.py $<TARGET_FILE:shadowbake> ${PROBE_TEST_DATA_DIR}
                   ${_work}/depfile)
  set_tests_properties(depfile_hostile_names PROPERTIES LABELS "cli;install" SKIP_REGULAR_EXPRESSION "PROBE-SKIP")
endif()
add_test(NAME install_completions
         COMMAND bash ${_inst}/completion_test.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_BINARY_DIR}/share/bash-completion/completions)
set_tests_properties(install_completions PROPERTIES LABELS install)
add_test(NAME install_deb_package COMMAND bash ${_inst}/deb_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${_work}/deb)
set_tests_properties(install_deb_package PROPERTIES LABELS install TIMEOUT 300)
add_test(NAME readme_examples
         COMMAND bash ${_inst}/readme_examples_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin ${_work}/readme)
set_tests_properties(readme_examples PROPERTIES LABELS "cli;install")
add_test(NAME docs_examples
         COMMAND bash ${_inst}/readme_examples_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin ${_work}/docs docs)
set_tests_properties(docs_examples PROPERTIES LABELS "cli;install;slow" TIMEOUT 600)
# add_subdirectory(probe) with PROBE_BUILD_TOOLS=OFF: configures and builds libprobe anew (label slow)
add_test(NAME install_add_subdirectory
         COMMAND bash -c "rm -rf \"$1\" && cmake -S \"$2/tests/subproject\" -B \"$1\" -G Ninja -DPROBE_SOURCE_DIR=\"$2\" -DCMAKE_BUILD_TYPE=Release >/dev/null && cmake --build \"$1\" --target app -j2 >/dev/null && \"$1/app\" \"$2/data_samples/ground_box_sun.gltf\" | grep -q '^Y00 0.282094792 triangles'"
                 _ ${_work}/subproject ${CMAKE_SOURCE_DIR})
set_tests_properties(install_add_subdirectory PROPERTIES LABELS "install;slow" TIMEOUT 900)
