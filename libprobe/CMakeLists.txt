# SPDX-License-Identifier: Apache-2.0
# libprobe: every algorithm of the toolchain, one folder per module under src/ (docs/architecture.md).

set(PROBE_LIB_SOURCES
  # core: layouts and texel geometry, quadrature, parallelFor, the plugin loader
  src/core/envmap_layout.cpp
  src/core/parallel.cpp
  src/core/plugin_loader.cpp
  # sun: the sun as a light (extraction from a map, the disc's irradiance)
  src/sun/sun.cpp
  # sh: SH basis, projection and its row loop, windows, engine profiles, irradiance
  src/sh/sh.cpp
  src/sh/sh_projection.cpp
  src/sh/sh_row_kernel.cpp
  src/sh/sh_profiles.cpp
  src/sh/sh_document.cpp
  src/sh/irradiance.cpp
  src/sh/irradiance_rows.cpp
  src/sh/sun_irradiance.cpp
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
  src/diff/diff_cube.cpp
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
  src/image/ibl_export.cpp
  # specular: GGX-prefiltered radiance cubes, BRDF lookup tables
  src/specular/specular_prefilter.cpp
  src/specular/brdf_lut.cpp
)

add_library(probe STATIC ${PROBE_LIB_SOURCES})
# The row loop is compiled for several ISAs that must give the same bits: never contract
# a * b + c into an FMA (GCC does by default for C++, Clang within an expression).
set_source_files_properties(src/sh/sh_row_kernel.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_library(probe::probe ALIAS probe)
target_include_directories(probe PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Only glm reaches the public headers; the rest is private (header-only JSON, libdl, tinygltf).
target_link_libraries(probe
  PUBLIC glm::glm nlohmann_json::nlohmann_json  # sh_document.h, sh_profiles.h: JSON documents
  PRIVATE $<BUILD_INTERFACE:probe_warnings> ${CMAKE_DL_LIBS})
# Plugins are looked for relative to the executable (docs/build.md#plugins): the install layout's
# ${CMAKE_INSTALL_LIBDIR}/probe seen from ${CMAKE_INSTALL_BINDIR}. No absolute path in libprobe.
file(RELATIVE_PATH PROBE_PLUGIN_RELATIVE_DIR /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR}/probe)
set(PROBE_PLUGIN_RELATIVE_DIR ${PROBE_PLUGIN_RELATIVE_DIR} PARENT_SCOPE)
target_compile_definitions(probe PRIVATE PROBE_PLUGIN_RELATIVE_DIR="${PROBE_PLUGIN_RELATIVE_DIR}")
# The one version macro: libprobe's, seen by every tool that links it ("generator" members, --version).
target_compile_definitions(probe PUBLIC PROBE_VERSION="${PROJECT_VERSION}")
probe_add_sanitizers(probe)
# The build tree's plugin folder, for executables that are never installed (tests, benchmarks):
# link this object library and the loader tries ${PROJECT_BINARY_DIR}/lib last.
add_library(probe_build_tree OBJECT src/core/build_tree_plugins.cpp)
target_compile_definitions(probe_build_tree PRIVATE PROBE_PLUGIN_BUILD_DIR="${PROJECT_BINARY_DIR}/lib")
# glTF loading: Debian ships tinygltf as a shared library (no TINYGLTF_IMPLEMENTATION).
# Images are decoded through tinygltf's stb_image decoder after stb_image has read their
# dimensions (scene/gltf_materials.cpp); Debian's tinygltf links the same libstb. An installed
# libprobe.a links both by name (-ltinygltf -lstb), so find_package(probe) needs neither package.
if(TARGET TinyGLTF::TinyGLTF)
  target_link_libraries(probe PRIVATE $<BUILD_INTERFACE:TinyGLTF::TinyGLTF> $<INSTALL_INTERFACE:tinygltf>)
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(PROBE_LIBSTB REQUIRED IMPORTED_TARGET GLOBAL stb)
target_link_libraries(probe PRIVATE $<BUILD_INTERFACE:PkgConfig::PROBE_LIBSTB> $<INSTALL_INTERFACE:stb>)

# The on-demand plugins: MODULEs in ${PROJECT_BINARY_DIR}/lib (installed in ${CMAKE_INSTALL_LIBDIR}/probe), each linking one heavy library that
# libprobe itself never links (it dlopen()s them, plugin_loader.h). Built with the library so the
# unit tests and every tool find them there. Only their entry points are exported.
#   probe_add_plugin(NAME SOURCE LIBRARIES...)
function(probe_add_plugin name source)
  add_library(${name} MODULE ${source})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE probe_warnings ${ARGN})
  set_target_properties(${name} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  probe_add_sanitizers(${name})
  add_dependencies(probe ${name})
  if(PROBE_INSTALL)
    install(TARGETS ${name} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/probe)
  endif()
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
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sun/sun_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh/sun_residual_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh/sh_projection_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh/sh_profiles_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh/irradiance_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sh/irradiance_rows_test.cpp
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
  ${CMAKE_CURRENT_SOURCE_DIR}/src/image/irradiance_maps_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/image/color_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/image/ktx2_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/image/ibl_export_test.cpp
  # specular
  ${CMAKE_CURRENT_SOURCE_DIR}/src/specular/specular_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/specular/brdf_lut_test.cpp
  PARENT_SCOPE)
