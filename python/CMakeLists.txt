# python: the Python module `impactfit` (docs/python.md), a pybind11 binding of
# fit/ and data/. Built when IMPACTFIT_PYTHON is on (default) and pybind11 and
# the Python 3 headers are found; skipped with a status message otherwise.
# Output: <build>/python/impactfit.<abi>.so, importable with that folder on
# sys.path (the tests and the notebooks do so).
if(NOT IMPACTFIT_PYTHON)
  message(STATUS "impactfit: Python module disabled (IMPACTFIT_PYTHON=OFF)")
  return()
endif()
if(IMPACTFIT_SANITIZE)
  # A sanitized extension cannot be loaded by an uninstrumented interpreter.
  message(STATUS "impactfit: Python module skipped in a sanitizer build (IMPACTFIT_SANITIZE)")
  return()
endif()
# Debian's interpreter (the one with numpy), unless told otherwise.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.7 CONFIG QUIET)  # 2.7: pybind11/stl/filesystem.h
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "impactfit: Python module skipped (needs pybind11 and the Python 3 headers: "
                 "Debian pybind11-dev python3-pybind11 python3-dev)")
  return()
endif()
message(STATUS "impactfit: Python module enabled (Python ${Python3_VERSION}, pybind11 ${pybind11_VERSION})")

# NO_EXTRAS: no link-time optimisation or stripping (the libraries are built without).
pybind11_add_module(impactfit_python MODULE NO_EXTRAS impactfit_module.cc)
target_link_libraries(impactfit_python PRIVATE impactfit_fit impactfit_data impactfit_warnings)
set_target_properties(impactfit_python PROPERTIES
  OUTPUT_NAME impactfit
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
set(IMPACTFIT_PYTHON_MODULE_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
set(IMPACTFIT_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)

# Installed under the prefix's site folder (Debian: lib/python3/dist-packages).
if(NOT DEFINED IMPACTFIT_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
            "import sysconfig; print(sysconfig.get_path('platlib', vars={'platbase': '.', 'base': '.'}))"
    OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  # Debian's default scheme is relative to /usr (local/lib/python3.X/dist-packages).
  string(REGEX REPLACE "^\\./" "" _site "${_site}")
  string(REGEX REPLACE "^local/" "" _site "${_site}")
  if(NOT _site OR IS_ABSOLUTE "${_site}")
    set(_site "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
  endif()
  set(IMPACTFIT_PYTHON_INSTALL_DIR "${_site}" CACHE STRING
      "Where the Python module is installed (relative to the prefix)")
endif()
install(TARGETS impactfit_python LIBRARY DESTINATION ${IMPACTFIT_PYTHON_INSTALL_DIR})
