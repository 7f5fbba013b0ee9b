# Installation of the ImpactFit libraries as a CMake package:
#   find_package(ImpactFit) ... target_link_libraries(app PRIVATE ImpactFit::fit)
#
# impactfit_install_library(<target> [EXPORT_NAME <name>])
#   One call per public library, after its target_link_libraries and
#   target_include_directories. It
#   - names the target ImpactFit::<name> for consumers (default: the target's
#     name without its impactfit_ prefix: impactfit_fit -> ImpactFit::fit) and
#     adds that name as an alias in the build tree as well;
#   - builds it position-independent, so that the static library can be
#     linked into a shared object (the Python module, a consumer's plugin);
#   - wraps the target's plain include folders in $<BUILD_INTERFACE:...>,
#     adds $<INSTALL_INTERFACE:include> and installs the content of each
#     folder (the headers, and generated ones such as the version header
#     under the build tree) into <prefix>/include;
#   - makes the shared warnings target impactfit_warnings build-only
#     ($<BUILD_INTERFACE:...>): a static library exports its private link
#     dependencies as $<LINK_ONLY:...>, and the warning flags are no business
#     of a consumer;
#   - installs the library into the export set ImpactFitTargets.
# The dependencies the exported targets need (public, or private ones of a
# static library) are found again by ImpactFitConfig.cmake
# (cmake/ImpactFitConfig.cmake.in): a library that brings a new one adds
# its find_dependency there.
include_guard(GLOBAL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(IMPACTFIT_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/ImpactFit"
    CACHE STRING "Where the CMake package files are installed (relative to the prefix)")
mark_as_advanced(IMPACTFIT_INSTALL_CMAKEDIR)
set(IMPACTFIT_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/impactfit")

function(impactfit_install_library target)
  cmake_parse_arguments(A "" "EXPORT_NAME" "" ${ARGN})
  if(A_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "impactfit_install_library(${target}): unknown arguments ${A_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT A_EXPORT_NAME)
    string(REGEX REPLACE "^impactfit_" "" A_EXPORT_NAME "${target}")
  endif()
  get_target_property(type ${target} TYPE)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${A_EXPORT_NAME})
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
  add_library(ImpactFit::${A_EXPORT_NAME} ALIAS ${target})

  # Include folders: build-tree paths for the build, <prefix>/include once installed.
  get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  set(wrapped "")
  if(dirs)
    foreach(d IN LISTS dirs)
      if(d MATCHES "^\\$<")
        list(APPEND wrapped "${d}")
      else()
        list(APPEND wrapped "$<BUILD_INTERFACE:${d}>")
        install(DIRECTORY "${d}/" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
      endif()
    endforeach()
  endif()
  list(APPEND wrapped "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  set_property(TARGET ${target} PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${wrapped}")

  # impactfit_warnings: build-only.
  get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
  if(links)
    set(kept "")
    foreach(l IN LISTS links)
      if(l STREQUAL "impactfit_warnings" OR l STREQUAL "$<LINK_ONLY:impactfit_warnings>")
        list(APPEND kept "$<BUILD_INTERFACE:impactfit_warnings>")
      else()
        list(APPEND kept "${l}")
      endif()
    endforeach()
    set_property(TARGET ${target} PROPERTY INTERFACE_LINK_LIBRARIES "${kept}")
  endif()

  install(TARGETS ${target} EXPORT ImpactFitTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# The export set and the package files; called once, at the end of the top
# CMakeLists.txt (after every impactfit_install_library).
function(impactfit_install_package)
  install(EXPORT ImpactFitTargets NAMESPACE ImpactFit:: FILE ImpactFitTargets.cmake
          DESTINATION ${IMPACTFIT_INSTALL_CMAKEDIR})
  configure_package_config_file(
    "${PROJECT_SOURCE_DIR}/cmake/ImpactFitConfig.cmake.in"
    "${PROJECT_BINARY_DIR}/ImpactFitConfig.cmake"
    INSTALL_DESTINATION ${IMPACTFIT_INSTALL_CMAKEDIR}
    PATH_VARS IMPACTFIT_INSTALL_DATADIR)
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/ImpactFitConfigVersion.cmake"
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES "${PROJECT_BINARY_DIR}/ImpactFitConfig.cmake"
                "${PROJECT_BINARY_DIR}/ImpactFitConfigVersion.cmake"
          DESTINATION ${IMPACTFIT_INSTALL_CMAKEDIR})
endfunction()
