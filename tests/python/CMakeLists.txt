# The Python module (python/, docs/python.md) under Debian's interpreter:
# unittest, the module's numbers against `impactfit predict --json`.
add_test(NAME PythonModule
         COMMAND ${IMPACTFIT_PYTHON_EXECUTABLE} -m unittest discover -v
                 -s ${CMAKE_CURRENT_SOURCE_DIR} -p "test_*.py")
set_tests_properties(PythonModule PROPERTIES LABELS fast TIMEOUT 300 ENVIRONMENT
  "IMPACTFIT_PYTHON_DIR=${IMPACTFIT_PYTHON_MODULE_DIR};IMPACTFIT_BIN=$<TARGET_FILE:impactfit>;IMPACTFIT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
