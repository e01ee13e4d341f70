gd_add_module(results PRIVATE_DEPS SQLite::SQLite3 nlohmann_json::nlohmann_json fmt::fmt)
