# PackageConsumer: cmake --install BUILD_DIR --prefix WORK_DIR/prefix, then
# the consumer project in SOURCE_DIR configured with
# CMAKE_PREFIX_PATH=WORK_DIR/prefix, built and run against the installed CLI's
# `predict --case T01 --json`; with PYTHON (and PYTHON_DIR, the module's
# folder under the prefix), the installed Python module imported from there
# finds the installed data and gives the same peak. Any failing step fails
# the test.
foreach(v BUILD_DIR WORK_DIR SOURCE_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${v}=... is required")
  endif()
endforeach()
set(prefix "${WORK_DIR}/prefix")
set(consumer_build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok")
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run("install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f lib/cmake/ImpactFit/ImpactFitConfig.cmake lib/cmake/ImpactFit/ImpactFitConfigVersion.cmake
          include/impactfit/core/version.h include/impactfit/fit/loading_function.h
          share/impactfit/coefficients/published.json bin/impactfit)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "install: ${prefix}/${f} missing")
  endif()
endforeach()

set(flags "")
if(SANITIZE)
  foreach(s IN LISTS SANITIZE)
    string(APPEND flags " -fsanitize=${s}")
  endforeach()
endif()
set(configure "${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${consumer_build}" -G "${GENERATOR}"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}"
    "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_CXX_FLAGS=${flags}"
    "-DCMAKE_EXE_LINKER_FLAGS=${flags}")
if(CXX_LAUNCHER)
  list(APPEND configure "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER}")
endif()
run("configure the consumer" ${configure})
run("build the consumer" "${CMAKE_COMMAND}" --build "${consumer_build}")

# The installed CLI's numbers for the same case, and the consumer's check of them.
run("installed impactfit predict" "${prefix}/bin/impactfit" predict --case T01 --json)
file(WRITE "${WORK_DIR}/T01.json" "${last_output}")
run("run the consumer" "${consumer_build}/impactfit_consumer" "${WORK_DIR}/T01.json")
message(STATUS "${last_output}")

if(PYTHON)
  file(WRITE "${WORK_DIR}/installed_module.py" [=[
import json, pathlib, sys
prefix, site, cli_json = pathlib.Path(sys.argv[1]), sys.argv[2], sys.argv[3]
sys.path.insert(0, str(prefix / site))
import impactfit
assert pathlib.Path(impactfit.__file__).resolve().is_relative_to(prefix.resolve()), impactfit.__file__
assert pathlib.Path(impactfit.data_dir()).resolve() == (prefix / "share" / "impactfit").resolve(), impactfit.data_dir()
mine = impactfit.predict(case="T01")["f_p_kN_per_m"]
theirs = json.loads(pathlib.Path(cli_json).read_text())["f_p_kN_per_m"]
assert mine == theirs, (mine, theirs)
print(f"installed module {impactfit.__file__}: data {impactfit.data_dir()}, f_p {mine} == CLI")
]=])
  run("the installed Python module" "${CMAKE_COMMAND}" -E env --unset=IMPACTFIT_DATA_DIR
      "${PYTHON}" "${WORK_DIR}/installed_module.py" "${prefix}" "${PYTHON_DIR}" "${WORK_DIR}/T01.json")
  message(STATUS "${last_output}")
endif()
