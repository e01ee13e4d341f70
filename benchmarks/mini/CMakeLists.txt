file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(gd_benchmarks STATIC ${sources})
target_include_directories(gd_benchmarks PUBLIC ${GD_INCLUDE_ROOT})
target_link_libraries(gd_benchmarks PUBLIC gd_assets PRIVATE gd_metrics fmt::fmt nlohmann_json::nlohmann_json)
