gd_add_test_suite(harness DEPS gd_benchmarks gd_synthetic fmt::fmt)
