gd_add_test_suite(render DEPS opencv::imgcodecs opencv::core fmt::fmt)
