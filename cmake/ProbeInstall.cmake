# SPDX-License-Identifier: Apache-2.0
# Install rules (GNUInstallDirs), the CMake package (probeConfig.cmake, probeConfigVersion.cmake,
# probeTargets.cmake, probeToolTargets.cmake, ProbeAssets.cmake), probe.pc, and cpack -G DEB
# (docs/build.md#install).
include(CMakePackageConfigHelpers)
set(PROBE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/probe)

# libprobe and its public headers
install(TARGETS probe EXPORT probeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/libprobe/include/probe DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT probeTargets NAMESPACE probe:: DESTINATION ${PROBE_CMAKE_DIR})

# the tools (plugins: libprobe/CMakeLists.txt, ${CMAKE_INSTALL_LIBDIR}/probe)
if(PROBE_BUILD_TOOLS)
  set(PROBE_INSTALLED_TOOLS "")
  foreach(t shproject irradiance shadowbake specular probeview probediff)
    if(TARGET ${t})
      list(APPEND PROBE_INSTALLED_TOOLS ${t})
    endif()
  endforeach()
  install(TARGETS ${PROBE_INSTALLED_TOOLS} EXPORT probeToolTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT probeToolTargets NAMESPACE probe:: DESTINATION ${PROBE_CMAKE_DIR})

  # Bash completions, printed by each tool from its own option table (`TOOL --bash-completion`,
  # tools/common/completion.h), and man pages converted from docs/man/TOOL.1.scd by scdoc.
  find_program(PROBE_SCDOC scdoc)
  if(NOT PROBE_SCDOC)
    message(WARNING "scdoc not found (apt-get install scdoc): no man pages")
  endif()
  set(PROBE_DOC_OUTPUTS "")
  foreach(t IN LISTS PROBE_INSTALLED_TOOLS)
    set(comp ${PROJECT_BINARY_DIR}/share/bash-completion/completions/${t})
    add_custom_command(OUTPUT ${comp}
      COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:${t}>|--bash-completion -DOUT=${comp}
              -P ${PROJECT_SOURCE_DIR}/cmake/ProbeRunToFile.cmake
      DEPENDS ${t} ${PROJECT_SOURCE_DIR}/cmake/ProbeRunToFile.cmake
      COMMENT "bash completion for ${t}" VERBATIM)
    install(FILES ${comp} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
    list(APPEND PROBE_DOC_OUTPUTS ${comp})
    if(PROBE_SCDOC)
      set(man ${PROJECT_BINARY_DIR}/share/man/man1/${t}.1)
      add_custom_command(OUTPUT ${man}
        COMMAND ${CMAKE_COMMAND} -DCMD=${PROBE_SCDOC} -DIN=${PROJECT_SOURCE_DIR}/docs/man/${t}.1.scd -DOUT=${man}
                -P ${PROJECT_SOURCE_DIR}/cmake/ProbeRunToFile.cmake
        DEPENDS ${PROJECT_SOURCE_DIR}/docs/man/${t}.1.scd ${PROJECT_SOURCE_DIR}/cmake/ProbeRunToFile.cmake
        COMMENT "man page ${t}.1" VERBATIM)
      install(FILES ${man} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
      list(APPEND PROBE_DOC_OUTPUTS ${man})
    endif()
  endforeach()
  add_custom_target(probe_docs ALL DEPENDS ${PROBE_DOC_OUTPUTS})
endif()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/probeConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/probeConfig.cmake INSTALL_DESTINATION ${PROBE_CMAKE_DIR})
# 0.x: a minor version may break the interface, so 0.2 accepts 0.2.* only.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/probeConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/probeConfig.cmake ${PROJECT_BINARY_DIR}/probeConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/ProbeAssets.cmake
              ${PROJECT_SOURCE_DIR}/cmake/ProbeRunToFile.cmake DESTINATION ${PROBE_CMAKE_DIR})

# pkg-config: relative to the .pc file's own folder, so a moved prefix still works.
file(RELATIVE_PATH PROBE_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" PROBE_PC_TO_PREFIX "${PROBE_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/probe.pc.in ${PROJECT_BINARY_DIR}/probe.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/probe.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# GLSL that engines may use, and the documentation
install(DIRECTORY ${PROJECT_SOURCE_DIR}/shaders/ DESTINATION ${CMAKE_INSTALL_DATADIR}/probe/shaders)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} PATTERN man EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# cpack -G DEB: the same install rules under /usr, Depends computed by dpkg-shlibdeps.
set(CPACK_PACKAGE_NAME probe)
set(CPACK_PACKAGE_VENDOR "probe")
set(CPACK_PACKAGE_CONTACT "probe maintainers <probe@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "environment maps to spherical harmonics, irradiance maps and glTF shadow maps")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
# libprobe.a's and the exported package's own requirements (headers, -ltinygltf -lstb)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libglm-dev, libtinygltf-dev, libstb-dev")
set(CPACK_GENERATOR DEB)
include(CPack)
