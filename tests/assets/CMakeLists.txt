gd_add_test_suite(assets)
