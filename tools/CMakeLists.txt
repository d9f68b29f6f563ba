# SPDX-License-Identifier: Apache-2.0
add_library(probe_cli_common STATIC common/cli_common.cpp common/env_options.cpp common/depfile.cpp
                                     common/completion.cpp)
target_include_directories(probe_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(probe_cli_common PUBLIC probe::probe CLI11::CLI11 nlohmann_json::nlohmann_json
                                       PRIVATE probe_warnings)
probe_add_sanitizers(probe_cli_common)

function(probe_add_tool name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE probe::probe probe_cli_common probe_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  probe_add_sanitizers(${name})
  if(TARGET probe_oiio)
    add_dependencies(${name} probe_oiio)
  endif()
endfunction()

probe_add_tool(shproject shproject/main.cpp)
probe_add_tool(probe_make_samples make_samples/main.cpp make_samples/env_samples.cpp make_samples/gltf_samples.cpp)
target_link_libraries(probe_make_samples PRIVATE OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)  # .hdr writing
# irradiance
probe_add_tool(irradiance irradiance/main.cpp)
# shadowbake
probe_add_tool(shadowbake shadowbake/main.cpp)
# specular
probe_add_tool(specular specular/main.cpp specular/ibl_outputs.cpp)
# probeview
add_subdirectory(probeview)
# probediff: semantic comparison of the tools' outputs (docs/probediff.md)
probe_add_tool(probediff probediff/main.cpp probediff/inputs.cpp probediff/report.cpp)

# probe::<tool>, the names the exported package gives them (ProbeAssets.cmake uses these), also
# inside this build (add_subdirectory with the tools on).
foreach(t shproject irradiance shadowbake specular probeview probediff)
  if(TARGET ${t})
    add_executable(probe::${t} ALIAS ${t})
  endif()
endforeach()
