# Synthetic human demonstrations: a hand of our own and its functional grasps.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(gd_synthetic STATIC ${sources})
target_include_directories(gd_synthetic PUBLIC ${GD_INCLUDE_ROOT})
target_link_libraries(gd_synthetic PUBLIC gd_assets gd_metrics gd_render gd_benchmarks
                      PRIVATE NLopt::nlopt fmt::fmt nlohmann_json::nlohmann_json)
