gd_add_module(results DEPS nlohmann_json::nlohmann_json PRIVATE_DEPS SQLite::SQLite3 fmt::fmt PkgConfig::CAIRO
              HDF5::HDF5)
