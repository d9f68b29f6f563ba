# SPDX-License-Identifier: Apache-2.0
# libprobe: every algorithm of the toolchain. Each area keeps its own block of sources.

set(PROBE_LIB_SOURCES
  # core: layouts, SH, projection, threading
  src/envmap_layout.cpp
  src/sh.cpp
  src/sh_projection.cpp
  src/sh_row_kernel.cpp
  src/env_input.cpp
  src/parallel.cpp
  # image I/O (EXR via the probe_exr plugin; .hdr/.pfm own reader; OIIO plugin loader)
  src/image_io.cpp
  src/exr_io.cpp
  src/hdr_reader.cpp
  src/oiio_loader.cpp
  src/plugin_loader.cpp
  # colour (OpenColorIO itself only in the probe_ocio plugin below)
  src/color.cpp
  # engine profiles
  src/sh_profiles.cpp
  # irradiance (issue 3)
  src/irradiance.cpp
  # shadows / glTF (issue 4)
  src/gltf_scene.cpp
  src/shadow_raster.cpp
  src/bvh.cpp
  src/shadow_bake.cpp
)

add_library(probe STATIC ${PROBE_LIB_SOURCES})
# The row loop is compiled for several ISAs that must give the same bits: never contract
# a * b + c into an FMA (GCC does by default for C++, Clang within an expression).
set_source_files_properties(src/sh_row_kernel.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_library(probe::probe ALIAS probe)
target_include_directories(probe PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(probe
  PUBLIC glm::glm
  PRIVATE probe_warnings
          nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_definitions(probe PRIVATE
  PROBE_PLUGIN_BUILD_DIR="${CMAKE_BINARY_DIR}/lib"
  PROBE_VERSION="${PROJECT_VERSION}")
probe_add_sanitizers(probe)
# glTF loading (issue 4): Debian ships tinygltf as a shared library (no TINYGLTF_IMPLEMENTATION).
if(TARGET TinyGLTF::TinyGLTF)
  target_link_libraries(probe PRIVATE TinyGLTF::TinyGLTF)
endif()

# The OpenImageIO-backed reader for every non-EXR/.hdr/.pfm format: a module loaded on demand.
if(TARGET OpenImageIO::OpenImageIO)
  add_library(probe_oiio MODULE src/oiio_plugin.cpp)
  target_include_directories(probe_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(probe_oiio PRIVATE probe_warnings OpenImageIO::OpenImageIO glm::glm)
  set_target_properties(probe_oiio PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  probe_add_sanitizers(probe_oiio)
  # Built with the library so the unit tests and every tool find it in ${CMAKE_BINARY_DIR}/lib
  # (the library itself never links it: it is dlopen()ed on demand).
  add_dependencies(probe probe_oiio)
endif()

# image I/O: the OpenEXR reader/writer, a module loaded on first EXR use (exr_plugin.h).
add_library(probe_exr MODULE src/exr_plugin.cpp)
target_include_directories(probe_exr PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(probe_exr PRIVATE probe_warnings OpenEXR::OpenEXR glm::glm)
set_target_properties(probe_exr PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
probe_add_sanitizers(probe_exr)
add_dependencies(probe probe_exr)

# threading: parallelFor's oneTBB worker pool, a module loaded on first parallel use
# (parallel_plugin.h).
add_library(probe_tbb MODULE src/tbb_plugin.cpp)
target_include_directories(probe_tbb PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(probe_tbb PRIVATE probe_warnings TBB::tbb)
set_target_properties(probe_tbb PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
probe_add_sanitizers(probe_tbb)
add_dependencies(probe probe_tbb)

# colour: the OpenColorIO side of color.h, a module loaded on demand (ocio_api.h, docs/color.md).
add_library(probe_ocio MODULE src/ocio_plugin.cpp)
target_include_directories(probe_ocio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(probe_ocio PRIVATE probe_warnings OpenColorIO::OpenColorIO glm::glm)
set_target_properties(probe_ocio PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
probe_add_sanitizers(probe_ocio)
add_dependencies(probe probe_ocio)

# Unit tests next to the code they test: one GoogleTest binary (see tests/CMakeLists.txt).
set(PROBE_UNIT_TEST_SOURCES
  # core
  ${CMAKE_CURRENT_SOURCE_DIR}/src/envmap_layout_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh_projection_test.cpp
  # image I/O
  ${CMAKE_CURRENT_SOURCE_DIR}/src/hdr_reader_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/exr_io_test.cpp
  # colour
  ${CMAKE_CURRENT_SOURCE_DIR}/src/color_test.cpp
  # engine profiles
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh_profiles_test.cpp
  # irradiance (issue 3)
  ${CMAKE_CURRENT_SOURCE_DIR}/src/irradiance_test.cpp
  # shadows / glTF (issue 4)
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gltf_scene_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shadow_raster_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bvh_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shadow_bake_test.cpp
  PARENT_SCOPE)
