gd_add_module(harness
  DEPS gd_assets gd_retarget gd_metrics gd_render gd_results
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json fmt::fmt TBB::tbb)

# The command line lives in its own folder so CLI11 compiles in one file only.
add_subdirectory(cli)
