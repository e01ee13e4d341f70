gd_add_test_suite(assets DEPS opencv::imgcodecs opencv::core)
