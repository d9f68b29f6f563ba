# SPDX-License-Identifier: Apache-2.0
# probeview: the OSMesa offscreen renderer.
#
# PROBE_WITH_OSMESA = AUTO (build when OSMesa, glad and stb are found), ON (fail when they are
# not), OFF (never). Without it the tool is not built and its tests are skipped, not failed.
#
# GL loading: a glad 2 loader (core 3.3, no extensions) generated at build time with Debian's
# python3-glad (`glad --reproducible`, offline) into ${CMAKE_CURRENT_BINARY_DIR}/generated/glad,
# loaded with gladLoadGL((GLADloadfunc)OSMesaGetProcAddress). The GLSL of shaders/ is embedded
# through ${CMAKE_CURRENT_BINARY_DIR}/generated/probe_shaders.h (no runtime shader paths).
string(TOUPPER "${PROBE_WITH_OSMESA}" _probe_osmesa_mode)
if(_probe_osmesa_mode STREQUAL "OFF")
  message(STATUS "probeview: not built (PROBE_WITH_OSMESA=OFF)")
  return()
endif()

set(_probe_view_missing "")
if(PKG_CONFIG_FOUND)
  pkg_check_modules(PROBE_OSMESA QUIET IMPORTED_TARGET osmesa)
  pkg_check_modules(PROBE_STB QUIET IMPORTED_TARGET stb)
endif()
if(NOT PROBE_OSMESA_FOUND)
  list(APPEND _probe_view_missing "OSMesa (pkg-config osmesa; Debian libosmesa6-dev)")
endif()
if(NOT PROBE_STB_FOUND)
  list(APPEND _probe_view_missing "stb (pkg-config stb; Debian libstb-dev)")
endif()
find_program(PROBE_GLAD_EXECUTABLE glad)
if(NOT PROBE_GLAD_EXECUTABLE)
  list(APPEND _probe_view_missing "glad (Debian python3-glad)")
endif()
if(_probe_view_missing)
  if(_probe_osmesa_mode STREQUAL "ON")
    message(FATAL_ERROR "probeview: PROBE_WITH_OSMESA=ON but missing: ${_probe_view_missing}")
  endif()
  message(STATUS "probeview: not built, missing: ${_probe_view_missing}")
  return()
endif()
message(STATUS "probeview: built against OSMesa ${PROBE_OSMESA_VERSION}")

set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)

# GL loader (glad 2, generated offline; compiled as C without the project's warning flags,
# it is generated code).
add_custom_command(
  OUTPUT ${_gen}/glad/src/gl.c ${_gen}/glad/include/glad/gl.h
  COMMAND ${PROBE_GLAD_EXECUTABLE} --quiet --reproducible --api gl:core=3.3 --extensions=
          --out-path ${_gen}/glad c
  COMMENT "Generating the glad GL 3.3 core loader"
  VERBATIM)
add_library(probeview_glad STATIC ${_gen}/glad/src/gl.c)
target_include_directories(probeview_glad PUBLIC ${_gen}/glad/include)

# Shaders embedded at build time.
file(GLOB _probe_shader_files CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/shaders/*.vert ${PROJECT_SOURCE_DIR}/shaders/*.frag ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
list(SORT _probe_shader_files)
string(REPLACE ";" "|" _probe_shader_arg "${_probe_shader_files}")
add_custom_command(
  OUTPUT ${_gen}/probe_shaders.h
  COMMAND ${CMAKE_COMMAND} -DOUT=${_gen}/probe_shaders.h -DSOURCES=${_probe_shader_arg}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${_probe_shader_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding shaders/ into probe_shaders.h"
  VERBATIM)
add_custom_target(probeview_shaders DEPENDS ${_gen}/probe_shaders.h)

# Everything but main(): linked by the tool and by the render tests (tests/render/).
add_library(probeview_core STATIC
  osmesa_context.cpp
  gl_loader.cpp
  gl_util.cpp
  shader_library.cpp
  sh_lighting.cpp
  sphere_render.cpp
  image_out.cpp
  draw2d.cpp
  sheet.cpp
  specular_sheet.cpp
  shadow_set.cpp
  scene_render.cpp
  ${_gen}/probe_shaders.h)
target_include_directories(probeview_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${_gen})
target_link_libraries(probeview_core
  PUBLIC probe::probe probeview_glad glm::glm
  PRIVATE probe_warnings PkgConfig::PROBE_OSMESA PkgConfig::PROBE_STB nlohmann_json::nlohmann_json OpenEXR::OpenEXR)
probe_add_sanitizers(probeview_core)

probe_add_tool(probeview main.cpp)
target_link_libraries(probeview PRIVATE probeview_core nlohmann_json::nlohmann_json)
