# The installed CMake package, used as an external project would: install this
# build into a temporary prefix, configure and build tests/package/consumer
# against it (find_package(ImpactFit)) and run it; with the Python module,
# import the installed one (run_consumer.cmake).
add_test(NAME PackageConsumer
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-test
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 "-DSANITIZE=${IMPACTFIT_SANITIZE}"
                 "-DPYTHON=$<$<TARGET_EXISTS:impactfit_python>:${IMPACTFIT_PYTHON_EXECUTABLE}>"
                 "-DPYTHON_DIR=${IMPACTFIT_PYTHON_INSTALL_DIR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
# Under the sanitizers (long_under_sanitizers) the release suite's run is the one that counts.
set_tests_properties(PackageConsumer PROPERTIES LABELS "fast;long_under_sanitizers" TIMEOUT 300)
