# Faults a user meets (a full disk, a second writer, configuration mistakes,
# odd paths, kills, damaged stores, read-only folders), driven through the real command line: ctest label `faults`.
add_executable(faults_tests faults_test.cc)
target_link_libraries(faults_tests PRIVATE gd_results gd_test_support fmt::fmt SQLite::SQLite3 GTest::gmock
                      GTest::gtest_main)
add_dependencies(faults_tests gdbench)
target_compile_definitions(faults_tests PRIVATE GD_GDBENCH="$<TARGET_FILE:gdbench>")
gtest_discover_tests(faults_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS faults TIMEOUT 600)
