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

# The on-demand plugins: MODULEs in ${CMAKE_BINARY_DIR}/lib, each linking one heavy library that
# libprobe itself never links (it dlopen()s them, plugin_loader.h). Built with the library so the
# unit tests and every tool find them there. Only their entry points are exported.
#   probe_add_plugin(NAME SOURCE LIBRARIES...)
function(probe_add_plugin name source)
  add_library(${name} MODULE ${source})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE probe_warnings ${ARGN})
  set_target_properties(${name} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  probe_add_sanitizers(${name})
  add_dependencies(probe ${name})
endfunction()

# image I/O: the OpenImageIO-backed reader for every non-EXR/.hdr/.pfm format (oiio_loader.h).
if(TARGET OpenImageIO::OpenImageIO)
  probe_add_plugin(probe_oiio src/oiio_plugin.cpp OpenImageIO::OpenImageIO glm::glm)
endif()
# image I/O: the OpenEXR reader/writer, loaded on first EXR use (exr_plugin.h).
probe_add_plugin(probe_exr src/exr_plugin.cpp OpenEXR::OpenEXR glm::glm)
# threading: parallelFor's oneTBB worker pool, loaded on first parallel use (parallel_plugin.h).
probe_add_plugin(probe_tbb src/tbb_plugin.cpp TBB::tbb)
# colour: the OpenColorIO side of color.h (ocio_api.h, docs/color.md).
probe_add_plugin(probe_ocio src/ocio_plugin.cpp OpenColorIO::OpenColorIO glm::glm)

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
