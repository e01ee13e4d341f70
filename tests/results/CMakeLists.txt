gd_add_test_suite(results DEPS SQLite::SQLite3 opencv::imgcodecs opencv::core fmt::fmt HDF5::HDF5)
