impactfit_add_test(cli_test SOURCES cli_test.cc LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(cli_test impactfit)
