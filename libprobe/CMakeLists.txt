# SPDX-License-Identifier: Apache-2.0
# libprobe: every algorithm of the toolchain, one folder per module under src/ (docs/architecture.md).

set(PROBE_LIB_SOURCES
  # core: layouts and texel geometry, quadrature, parallelFor, the plugin loader
  src/core/envmap_layout.cpp
  src/core/parallel.cpp
  src/core/plugin_loader.cpp
  # sh: SH basis, projection and its row loop, windows, engine profiles, irradiance
  src/sh/sh.cpp
  src/sh/sh_projection.cpp
  src/sh/sh_row_kernel.cpp
  src/sh/sh_profiles.cpp
  src/sh/sh_document.cpp
  src/sh/irradiance.cpp
  # scene: the Scene types, glTF 2.0 loading into Scene
  src/scene/scene.cpp
  src/scene/gltf_scene.cpp
  src/scene/gltf_schema.cpp
  src/scene/gltf_accessor.cpp
  src/scene/gltf_materials.cpp
  # shadow: rasteriser, BVH oracle, light planning and baking
  src/shadow/shadow_raster.cpp
  src/shadow/bvh.cpp
  src/shadow/shadow_bake.cpp
  src/shadow/shadow_sidecar.cpp
  # diff: comparison of the tools' outputs (probediff)
  src/diff/diff_sh.cpp
  src/diff/diff_env.cpp
  src/diff/diff_shadow.cpp
  src/diff/diff_tolerance.cpp
  # image: image I/O (EXR through probe_exr, own .hdr/PFM reader, OIIO through probe_oiio),
  # colour (OpenColorIO through probe_ocio), environment-map input
  src/image/image_io.cpp
  src/image/exr_io.cpp
  src/image/hdr_reader.cpp
  src/image/oiio_loader.cpp
  src/image/color.cpp
  src/image/env_input.cpp
  src/image/ktx2.cpp
  # specular: GGX-prefiltered radiance cubes, BRDF lookup tables
  src/specular/specular_prefilter.cpp
  src/specular/brdf_lut.cpp
)

add_library(probe STATIC ${PROBE_LIB_SOURCES})
# The row loop is compiled for several ISAs that must give the same bits: never contract
# a * b + c into an FMA (GCC does by default for C++, Clang within an expression).
set_source_files_properties(src/sh/sh_row_kernel.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_library(probe::probe ALIAS probe)
target_include_directories(probe PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(probe
  PUBLIC glm::glm nlohmann_json::nlohmann_json  # sh_document.h, sh_profiles.h: JSON documents
  PRIVATE probe_warnings ${CMAKE_DL_LIBS})
target_compile_definitions(probe PRIVATE PROBE_PLUGIN_BUILD_DIR="${CMAKE_BINARY_DIR}/lib")
# The one version macro: libprobe's, seen by every tool that links it ("generator" members, --version).
target_compile_definitions(probe PUBLIC PROBE_VERSION="${PROJECT_VERSION}")
probe_add_sanitizers(probe)
# glTF loading: Debian ships tinygltf as a shared library (no TINYGLTF_IMPLEMENTATION).
# Images are decoded through tinygltf's stb_image decoder after stb_image has read their
# dimensions (scene/gltf_materials.cpp); Debian's tinygltf links the same libstb.
if(TARGET TinyGLTF::TinyGLTF)
  target_link_libraries(probe PRIVATE TinyGLTF::TinyGLTF)
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(PROBE_LIBSTB REQUIRED IMPORTED_TARGET GLOBAL stb)
target_link_libraries(probe PRIVATE PkgConfig::PROBE_LIBSTB)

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
  probe_add_plugin(probe_oiio src/plugins/oiio/oiio_plugin.cpp OpenImageIO::OpenImageIO glm::glm)
endif()
# image I/O: the OpenEXR reader/writer, loaded on first EXR use (exr_plugin.h).
probe_add_plugin(probe_exr src/plugins/exr/exr_plugin.cpp OpenEXR::OpenEXR glm::glm)
# threading: parallelFor's oneTBB worker pool, loaded on first parallel use (parallel_plugin.h).
probe_add_plugin(probe_tbb src/plugins/tbb/tbb_plugin.cpp TBB::tbb)
# colour: the OpenColorIO side of color.h (ocio_api.h, docs/color.md).
probe_add_plugin(probe_ocio src/plugins/ocio/ocio_plugin.cpp OpenColorIO::OpenColorIO glm::glm)

# Unit tests next to the code they test: one GoogleTest binary (see tests/CMakeLists.txt).
set(PROBE_UNIT_TEST_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/core/envmap_layout_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh/sh_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh/sh_projection_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh/sh_profiles_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh/irradiance_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh/sh_document_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene/gltf_scene_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene/gltf_hostile_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shadow/shadow_raster_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shadow/bvh_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shadow/shadow_bake_test.cpp
  # diff
  ${CMAKE_CURRENT_SOURCE_DIR}/src/diff/diff_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shadow/shadow_sidecar_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/image/hdr_reader_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/image/exr_io_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/image/color_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/image/ktx2_test.cpp
  # specular
  ${CMAKE_CURRENT_SOURCE_DIR}/src/specular/specular_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/specular/brdf_lut_test.cpp
  PARENT_SCOPE)
