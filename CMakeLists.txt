# ImpactFit: impact loading functions of dry granular flows on rigid barriers.
# 3.18: FindPython3's Development.Module (the Python module); policies as of 3.25.
cmake_minimum_required(VERSION 3.18...3.25)
project(impactfit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IMPACTFIT_WERROR "Treat warnings as errors" ON)
set(IMPACTFIT_SANITIZE "" CACHE STRING "Sanitizers, e.g. address;undefined")
option(IMPACTFIT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(IMPACTFIT_SLOW_TESTS "With the tests: also build and register the suites labelled slow" ON)
option(IMPACTFIT_BUILD_BENCH "Build the benchmark programs" ON)
option(IMPACTFIT_MPI "Build `campaign --mpi` when an MPI library is found (optional)" ON)
option(IMPACTFIT_PYTHON "Build the Python module `impactfit` when pybind11 and the Python 3 headers are found (optional)" ON)

include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)
include(cmake/Version.cmake)
include(cmake/ImpactFitInstall.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.0 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)  # the C API (data/src/hdf5_util.cc); HL: dimension scales (H5DS)
find_package(tomlplusplus 3 REQUIRED)  # measurement sidecars (.toml)
find_package(CLI11 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Boost 1.71 REQUIRED)  # header-only: Boost.Math (Student t)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# MPI is optional: without it `campaign --mpi` says "built without MPI".
if(IMPACTFIT_MPI)
  find_package(MPI COMPONENTS C)
endif()
if(MPI_C_FOUND)
  message(STATUS "impactfit: campaign --mpi enabled (MPI ${MPI_C_VERSION}, ${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "impactfit: campaign --mpi disabled (no MPI found or IMPACTFIT_MPI=OFF)")
endif()

# Where the packaged data files (coefficients, campaigns) live in the source tree.
set(IMPACTFIT_SOURCE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

add_subdirectory(core)
add_subdirectory(dem)
add_subdirectory(fit)
add_subdirectory(data)
add_subdirectory(pipeline)
add_subdirectory(apps)
# The Python module (docs/python.md): build/python/impactfit*.so.
add_subdirectory(python)

if(IMPACTFIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  # Committed notebooks carry no outputs (standard library only, fast).
  find_program(IMPACTFIT_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(IMPACTFIT_PYTHON3)
    add_test(NAME notebooks_outputs_stripped
             COMMAND "${IMPACTFIT_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/notebooks/strip_outputs.py"
                     --check)
  endif()
endif()
# Notebooks (notebooks/README.md): `cmake --build build --target notebooks` builds their
# inputs from the bundled records if missing and executes them headless (HTML and PNG
# under build/notebooks/); needs the Debian python3-* and jupyter-nbconvert packages.
add_custom_target(notebooks
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/notebooks/run.sh" --build-dir "${CMAKE_BINARY_DIR}"
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  USES_TERMINAL
  COMMENT "Executing the notebooks headless (notebooks/run.sh)")
add_dependencies(notebooks impactfit)
if(TARGET impactfit_python)
  add_dependencies(notebooks impactfit_python)  # predict_grid.py's sweeps
endif()

if(IMPACTFIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

install(DIRECTORY data/coefficients data/campaigns data/examples data/records
        DESTINATION ${IMPACTFIT_INSTALL_DATADIR})
# The CMake package (find_package(ImpactFit), cmake/ImpactFitInstall.cmake).
impactfit_install_package()
