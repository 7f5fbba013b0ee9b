# GoogleTest suites, mirroring the modules. impactfit_add_test(NAME SOURCES ... LIBS ... [LABELS L])
# with one label L: fast (the default), slow (minutes in a release build) or
# long_under_sanitizers (seconds in a release build, minutes under ASan+UBSan).
include(GoogleTest)
# Test support shared by every suite: support/temp_dir.h (one temporary folder per test).
add_library(impactfit_test_support INTERFACE)
target_include_directories(impactfit_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(impactfit_test_support INTERFACE GTest::gtest)
# With IMPACTFIT_SLOW_TESTS=OFF a suite labelled slow is left out of the default
# build and of CTest (the target still exists: `cmake --build . --target NAME`).
function(impactfit_add_test name)
  cmake_parse_arguments(T "" "LABELS" "SOURCES;LIBS" ${ARGN})
  if(NOT T_LABELS)
    set(T_LABELS fast)
  endif()
  set(skip OFF)
  if(T_LABELS STREQUAL "slow" AND NOT IMPACTFIT_SLOW_TESTS)
    set(skip ON)
  endif()
  if(skip)
    add_executable(${name} EXCLUDE_FROM_ALL ${T_SOURCES})
  else()
    add_executable(${name} ${T_SOURCES})
  endif()
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock impactfit_warnings
    impactfit_test_support)
  if(NOT skip)
    # One label per suite: CMake 3.25's discovery does not pass a list through.
    gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(dem)
add_subdirectory(fit)
add_subdirectory(data)
add_subdirectory(apps)
add_subdirectory(pipeline)
# libFuzzer targets need clang (tests/fuzz/run.sh builds them).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_subdirectory(fuzz)
endif()
add_subdirectory(scene)
add_subdirectory(impact)
# The resolution study's libraries live in bench/ (built with IMPACTFIT_BUILD_BENCH).
if(IMPACTFIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
impactfit_add_test(temp_dir_test SOURCES support/temp_dir_test.cc)
# The installed CMake package used by an external project (tests/package).
add_subdirectory(package)
# The Python module against the CLI (tests/python), when it is built.
if(TARGET impactfit_python)
  add_subdirectory(python)
endif()
