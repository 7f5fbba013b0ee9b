# An external project built against an installed ImpactFit (tests/package):
# find_package(ImpactFit) and its targets, as docs/python.md and the README
# describe.
cmake_minimum_required(VERSION 3.18...3.25)
project(impactfit_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ImpactFit 0.1 REQUIRED)
add_executable(impactfit_consumer main.cc)
target_compile_options(impactfit_consumer PRIVATE -Wall -Wextra -Werror)
target_link_libraries(impactfit_consumer PRIVATE ImpactFit::fit ImpactFit::data ImpactFit::core
                      ImpactFit::dem ImpactFit::scene ImpactFit::impact
                      nlohmann_json::nlohmann_json)
target_compile_definitions(impactfit_consumer PRIVATE
                           IMPACTFIT_CONSUMER_DATA_DIR="${ImpactFit_DATA_DIR}")
