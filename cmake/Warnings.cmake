# One shared warnings target: every ImpactFit target links it.
add_library(impactfit_warnings INTERFACE)
target_compile_options(impactfit_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(IMPACTFIT_WERROR)
  target_compile_options(impactfit_warnings INTERFACE -Werror)
endif()
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string
# operator+ at -O2 (GCC bug 105651); nothing in our code triggers it.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(impactfit_warnings INTERFACE -Wno-restrict)
endif()
