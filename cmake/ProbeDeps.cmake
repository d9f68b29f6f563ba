# SPDX-License-Identifier: Apache-2.0
# Finds the Debian 12 dependency stack and works around its two packaging bugs
# (see docs/build.md): non-existent INTERFACE_INCLUDE_DIRECTORIES entries, and
# OpenColorIO's config living in /usr/share/cmake.

function(probe_drop_missing_includes target)
  if(NOT TARGET ${target})
    return()
  endif()
  get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT dirs)
    return()
  endif()
  set(kept "")
  foreach(d IN LISTS dirs)
    if(d MATCHES "^\\$<" OR EXISTS "${d}")
      list(APPEND kept "${d}")
    endif()
  endforeach()
  set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${kept}")
endfunction()

find_package(OpenEXR CONFIG REQUIRED)
find_package(OpenColorIO CONFIG REQUIRED PATHS /usr/share/cmake)
probe_drop_missing_includes(OpenColorIO::OpenColorIO)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)  # only for the probe_tbb plugin
find_package(Threads REQUIRED)
find_package(TinyGLTF CONFIG QUIET)
if(PROBE_BUILD_TOOLS)
  find_package(CLI11 CONFIG REQUIRED)  # the tools' command lines only
endif()
# OpenImageIO is only for the on-demand plugin (libprobe/oiio_plugin).
find_package(OpenImageIO CONFIG QUIET)
probe_drop_missing_includes(OpenImageIO::OpenImageIO)
probe_drop_missing_includes(OpenImageIO::OpenImageIO_Util)
find_package(GTest CONFIG QUIET)
find_package(benchmark CONFIG QUIET)
find_package(PkgConfig QUIET)
