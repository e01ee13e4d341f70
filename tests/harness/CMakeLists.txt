gd_add_test_suite(harness DEPS gd_benchmarks gd_synthetic fmt::fmt opencv::imgcodecs opencv::core
                  nlohmann_json::nlohmann_json)
# The provider tests run the real command line.
add_dependencies(harness_tests gdbench)
target_compile_definitions(harness_tests PRIVATE GD_GDBENCH="$<TARGET_FILE:gdbench>")
