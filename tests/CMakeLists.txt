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
