# libFuzzer target for the measurement CSV reader; clang only. Built and run
# by tests/fuzz/run.sh in its own build folder (everything instrumented).
add_executable(measurement_csv_fuzz measurement_csv_fuzz.cc)
target_compile_options(measurement_csv_fuzz PRIVATE -fsanitize=fuzzer,address)
target_link_options(measurement_csv_fuzz PRIVATE -fsanitize=fuzzer,address)
target_link_libraries(measurement_csv_fuzz PRIVATE impactfit_data impactfit_warnings)
