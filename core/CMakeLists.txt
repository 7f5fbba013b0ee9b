# core: the tiny shared kernel (errors, version) that every module may use.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/impactfit/core/version.h @ONLY)
add_library(impactfit_core INTERFACE)
target_include_directories(impactfit_core INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/include)
impactfit_install_library(impactfit_core)
