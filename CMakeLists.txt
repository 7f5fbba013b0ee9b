# ImpactFit: impact loading functions of dry granular flows on rigid barriers.
cmake_minimum_required(VERSION 3.25)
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
option(IMPACTFIT_BUILD_BENCH "Build the benchmark programs" ON)

include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)
include(cmake/Version.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.0 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(CLI11 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Where the packaged data files (coefficients, campaigns) live in the source tree.
set(IMPACTFIT_SOURCE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

add_subdirectory(core)
add_subdirectory(dem)
add_subdirectory(fit)
add_subdirectory(data)
add_subdirectory(apps)

if(IMPACTFIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(IMPACTFIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

include(GNUInstallDirs)
install(DIRECTORY data/coefficients data/campaigns data/examples
        DESTINATION ${CMAKE_INSTALL_DATADIR}/impactfit)
