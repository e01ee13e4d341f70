gd_add_test_suite(harness DEPS gd_benchmarks fmt::fmt)
