# libFuzzer target for the measurement CSV reader; clang only. Built and run
# by tests/fuzz/run.sh in its own build folder (everything instrumented). It
# compiles the reader's own sources (data/src/measurement_csv.cc and the text
# table it parses with) rather than linking impactfit_data, whose fit and dem
# dependencies would be built with the fuzzer's instrumentation for nothing.
add_executable(measurement_csv_fuzz measurement_csv_fuzz.cc
  ${PROJECT_SOURCE_DIR}/data/src/measurement_csv.cc
  ${PROJECT_SOURCE_DIR}/data/src/text_table.cc)
target_include_directories(measurement_csv_fuzz PRIVATE
  ${PROJECT_SOURCE_DIR}/data/include ${PROJECT_SOURCE_DIR}/fit/include)
target_compile_options(measurement_csv_fuzz PRIVATE -fsanitize=fuzzer,address)
target_link_options(measurement_csv_fuzz PRIVATE -fsanitize=fuzzer,address)
target_link_libraries(measurement_csv_fuzz PRIVATE impactfit_core impactfit_warnings)
