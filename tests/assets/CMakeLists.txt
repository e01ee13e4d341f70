gd_add_test_suite(assets DEPS gd_opencv)
