# SPDX-License-Identifier: Apache-2.0
# Asset steps with the probe tools (docs/build.md#asset-steps). Each function adds one custom
# command; a target that lists its outputs (add_custom_target(... DEPENDS ...), or sources) runs it.
# Relative INPUT/SH/GLTF paths are relative to the current source folder, relative OUTPUT/PREFIX/
# MANIFEST paths to the current binary folder. The tools are probe::shproject, probe::irradiance,
# probe::specular and probe::shadowbake (imported by find_package(probe), aliases inside probe's
# own build).
#
#   probe_sh(OUTPUT sky.json INPUT sky.exr [FORMAT json|gltf|threejs|...] [OPTIONS ...] [DEPENDS ...])
#   probe_irradiance(OUTPUT irr.exr INPUT sky.exr | SH sky.json [OPTIONS ...] [DEPENDS ...])
#   probe_specular(OUTPUT sky.ktx2 INPUT sky.exr [OPTIONS ...] [DEPENDS ...])
#   probe_shadow_maps(GLTF scene.gltf PREFIX ${dir}/scene MANIFEST ${dir}/scene.shadows.json
#                     [OUTPUTS_VAR var] [OPTIONS ...] [DEPENDS ...])
include_guard(GLOBAL)
set(_PROBE_ASSETS_DIR "${CMAKE_CURRENT_LIST_DIR}")  # ProbeRunToFile.cmake is installed beside this file
# CMake 3.25 rewrites a custom command's depfile for Ninja (policy CMP0116 NEW) and writes `$` and
# `#` back unescaped, so a texture named Logo$1.png or a buffer named a#1.bin would read as two
# missing files and keep the step dirty forever. shadowbake's depfile is already Ninja's syntax
# (docs/shadowbake.md#depfiles): the functions below are defined with CMP0116 OLD, which hands it
# to Ninja unchanged. Its target is then the manifest as written on the command line, so the
# command runs in the top binary folder with the manifest relative to it, the name Ninja knows.
cmake_policy(PUSH)
cmake_policy(SET CMP0116 OLD)

function(_probe_abs out path base)
  get_filename_component(p "${path}" ABSOLUTE BASE_DIR "${base}")
  set(${out} "${p}" PARENT_SCOPE)
endfunction()

function(_probe_require fn)
  foreach(kw IN LISTS ARGN)
    if(NOT arg_${kw})
      message(FATAL_ERROR "${fn}: ${kw} is required")
    endif()
  endforeach()
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "${fn}: unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
endfunction()

function(_probe_tool out tool)
  if(NOT TARGET probe::${tool})
    message(FATAL_ERROR "ProbeAssets: probe::${tool} is not available (probe built without its tools?)")
  endif()
  set(${out} probe::${tool} PARENT_SCOPE)
endfunction()

# SH coefficients (or an engine profile) of one environment map: shproject INPUT -o OUTPUT.
function(probe_sh)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "OUTPUT;INPUT;FORMAT" "OPTIONS;DEPENDS")
  _probe_require(probe_sh OUTPUT INPUT)
  _probe_tool(tool shproject)
  _probe_abs(in "${arg_INPUT}" "${CMAKE_CURRENT_SOURCE_DIR}")
  _probe_abs(out "${arg_OUTPUT}" "${CMAKE_CURRENT_BINARY_DIR}")
  set(format "")
  if(arg_FORMAT)
    set(format --format ${arg_FORMAT})
  endif()
  get_filename_component(dir "${out}" DIRECTORY)
  add_custom_command(OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${dir}"
    COMMAND ${tool} "${in}" ${format} ${arg_OPTIONS} -q -o "${out}"
    DEPENDS "${in}" ${tool} ${arg_DEPENDS}
    COMMENT "probe_sh: ${arg_OUTPUT}" VERBATIM)
endfunction()

# An irradiance map, from an environment map (INPUT) or from shproject's JSON (SH).
function(probe_irradiance)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "OUTPUT;INPUT;SH" "OPTIONS;DEPENDS")
  _probe_require(probe_irradiance OUTPUT)
  if((arg_INPUT AND arg_SH) OR (NOT arg_INPUT AND NOT arg_SH))
    message(FATAL_ERROR "probe_irradiance: exactly one of INPUT and SH is required")
  endif()
  _probe_tool(tool irradiance)
  _probe_abs(out "${arg_OUTPUT}" "${CMAKE_CURRENT_BINARY_DIR}")
  if(arg_INPUT)
    _probe_abs(in "${arg_INPUT}" "${CMAKE_CURRENT_SOURCE_DIR}")
    set(source "${in}")
  else()
    _probe_abs(in "${arg_SH}" "${CMAKE_CURRENT_BINARY_DIR}")
    set(source --sh "${in}")
  endif()
  get_filename_component(dir "${out}" DIRECTORY)
  add_custom_command(OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${dir}"
    COMMAND ${tool} ${source} ${arg_OPTIONS} -q -o "${out}"
    DEPENDS "${in}" ${tool} ${arg_DEPENDS}
    COMMENT "probe_irradiance: ${arg_OUTPUT}" VERBATIM)
endfunction()

# A GGX-prefiltered radiance cube with every mip level in one KTX2 file: specular INPUT -o OUTPUT.
# The JSON summary specular prints goes to OUTPUT with .json appended.
function(probe_specular)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "OUTPUT;INPUT" "OPTIONS;DEPENDS")
  _probe_require(probe_specular OUTPUT INPUT)
  if(NOT arg_OUTPUT MATCHES "\\.ktx2$")
    message(FATAL_ERROR "probe_specular: OUTPUT must name a .ktx2 file")
  endif()
  _probe_tool(tool specular)
  _probe_abs(in "${arg_INPUT}" "${CMAKE_CURRENT_SOURCE_DIR}")
  _probe_abs(out "${arg_OUTPUT}" "${CMAKE_CURRENT_BINARY_DIR}")
  get_filename_component(dir "${out}" DIRECTORY)
  set(cmd "$<TARGET_FILE:${tool}>|${in}")
  foreach(o IN LISTS arg_OPTIONS)
    string(APPEND cmd "|${o}")
  endforeach()
  add_custom_command(OUTPUT "${out}" "${out}.json"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${dir}"
    COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}|-q|-o|${out}" "-DOUT=${out}.json"
            -P "${_PROBE_ASSETS_DIR}/ProbeRunToFile.cmake"
    DEPENDS "${in}" ${tool} ${arg_DEPENDS}
    COMMENT "probe_specular: ${arg_OUTPUT}" VERBATIM)
endfunction()

# Shadow maps of a glTF scene. The maps a run writes are asked at configure time
# (shadowbake --print-outputs, re-run when the glTF changes) and declared as further OUTPUTs after
# the manifest (not BYPRODUCTS: the Makefile generator writes no rule for a byproduct, so a target
# could not depend on a map, nor would a deleted map be re-made); the
# depfile makes every buffer and image the scene reads a dependency. OUTPUTS_VAR receives the
# manifest followed by every map.
function(probe_shadow_maps)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "GLTF;PREFIX;MANIFEST;OUTPUTS_VAR" "OPTIONS;DEPENDS")
  _probe_require(probe_shadow_maps GLTF PREFIX MANIFEST)
  _probe_tool(tool shadowbake)
  _probe_abs(gltf "${arg_GLTF}" "${CMAKE_CURRENT_SOURCE_DIR}")
  _probe_abs(prefix "${arg_PREFIX}" "${CMAKE_CURRENT_BINARY_DIR}")
  _probe_abs(manifest "${arg_MANIFEST}" "${CMAKE_CURRENT_BINARY_DIR}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${gltf}")
  get_target_property(imported ${tool} IMPORTED)
  if(NOT imported)
    message(FATAL_ERROR "probe_shadow_maps: needs an installed shadowbake (find_package(probe)): "
                        "the maps are listed at configure time by running it")
  endif()
  get_target_property(exe ${tool} LOCATION)
  get_filename_component(dir "${manifest}" DIRECTORY)
  string(MD5 key "${manifest}")
  set(depfile "${dir}/.probe_shadow_maps_${key}.d")
  # inside the build tree: paths relative to it, as Ninja names the outputs (see above)
  file(RELATIVE_PATH rel_manifest "${CMAKE_BINARY_DIR}" "${manifest}")
  file(RELATIVE_PATH rel_prefix "${CMAKE_BINARY_DIR}" "${prefix}")
  if(rel_manifest MATCHES "^\\.\\./" OR rel_prefix MATCHES "^\\.\\./")
    set(rel_manifest "${manifest}")
    set(rel_prefix "${prefix}")
  endif()
  set(args "${gltf}" -o "${rel_prefix}" --manifest "${rel_manifest}" ${arg_OPTIONS})
  execute_process(COMMAND "${exe}" ${args} --print-outputs WORKING_DIRECTORY "${CMAKE_BINARY_DIR}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE listed ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "probe_shadow_maps: shadowbake --print-outputs failed (exit ${rc}): ${err}")
  endif()
  string(REGEX REPLACE "\n$" "" listed "${listed}")
  string(REPLACE ";" "\\;" listed "${listed}")
  string(REPLACE "\n" ";" listed "${listed}")
  list(REMOVE_ITEM listed "${rel_manifest}")
  list(TRANSFORM listed PREPEND "${CMAKE_BINARY_DIR}/" REGEX "^[^/]")
  add_custom_command(OUTPUT "${manifest}" ${listed}
    COMMAND ${CMAKE_COMMAND} -E make_directory "${dir}"
    COMMAND ${tool} ${args} -q --depfile "${depfile}"
    DEPENDS "${gltf}" ${tool} ${arg_DEPENDS}
    DEPFILE "${depfile}"
    WORKING_DIRECTORY "${CMAKE_BINARY_DIR}"
    COMMENT "probe_shadow_maps: ${arg_MANIFEST}" VERBATIM)
  if(arg_OUTPUTS_VAR)
    set(${arg_OUTPUTS_VAR} "${manifest}" ${listed} PARENT_SCOPE)
  endif()
endfunction()

cmake_policy(POP)
