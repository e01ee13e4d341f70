gd_add_module(metrics DEPS gd_assets PRIVATE_DEPS fcl fmt::fmt nlohmann_json::nlohmann_json)
