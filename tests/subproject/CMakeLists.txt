# SPDX-License-Identifier: Apache-2.0
# probe inside another project with add_subdirectory and PROBE_BUILD_TOOLS=OFF: only libprobe, its
# plugins and their dependencies are needed (docs/build.md#install). Built by the ctest
# install_add_subdirectory:
#   cmake -S tests/subproject -B B -DPROBE_SOURCE_DIR=. && cmake --build B --target app
cmake_minimum_required(VERSION 3.25)
project(probe_subproject LANGUAGES CXX)
set(PROBE_BUILD_TOOLS OFF)
set(PROBE_BUILD_TESTS OFF)
set(PROBE_BUILD_BENCH OFF)
add_subdirectory(${PROBE_SOURCE_DIR} probe)
if(TARGET probe_cli_common OR TARGET shproject OR DEFINED CLI11_DIR)
  message(FATAL_ERROR "PROBE_BUILD_TOOLS=OFF still configured the tools or looked for CLI11")
endif()
add_executable(app ${CMAKE_CURRENT_SOURCE_DIR}/../consumer/main.cpp)
target_link_libraries(app PRIVATE probe::probe)
