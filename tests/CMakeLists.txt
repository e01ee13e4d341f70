find_package(GTest 1.12 REQUIRED)
include(GoogleTest)

add_library(gd_test_support STATIC support/test_support.cc)
target_include_directories(gd_test_support PUBLIC ${GD_INCLUDE_ROOT})
target_link_libraries(gd_test_support PUBLIC GTest::gtest)
target_compile_definitions(gd_test_support PUBLIC GD_SHARED_DIR="${GD_SHARED_DIR}"
                           GD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_subdirectory(assets)
add_subdirectory(faults)
add_subdirectory(metrics)
add_subdirectory(harness)
add_subdirectory(render)
add_subdirectory(results)
add_subdirectory(retarget)

# libFuzzer on the readers of outside bytes (scripts/fuzz.sh: its own clang
# build in build-fuzz/, a fixed number of runs per target, fixed seed).
add_test(NAME fuzz_readers COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh)
# COST: the longest test (its own build) starts first, beside the others.
set_tests_properties(fuzz_readers PROPERTIES LABELS fuzz TIMEOUT 1800 COST 100000
                     ENVIRONMENT "GD_JOBS=1;GD_SHARED_DIR=${GD_SHARED_DIR}")
