gd_add_test_suite(retarget DEPS gd_render fmt::fmt)
