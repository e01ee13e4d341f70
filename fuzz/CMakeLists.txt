# One libFuzzer program per <reader>_fuzz.cc, each feeding its input to one
# reader of outside bytes; scripts/fuzz.sh builds and runs them.
file(GLOB targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
foreach(source ${targets})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE gd_assets gd_metrics gd_results)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# The suite reader and what it calls, without the methods and benchmarks
# (suite_fuzz.cc registers stand-ins): a sanitized build of all of harness
# would double CI's time.
target_sources(suite_fuzz PRIVATE
  ${PROJECT_SOURCE_DIR}/harness/suite.cc ${PROJECT_SOURCE_DIR}/harness/observation.cc
  ${PROJECT_SOURCE_DIR}/harness/trial_render.cc ${PROJECT_SOURCE_DIR}/harness/registry.cc
  ${PROJECT_SOURCE_DIR}/harness/provider.cc ${PROJECT_SOURCE_DIR}/harness/stop.cc
  ${PROJECT_SOURCE_DIR}/harness/benchmark.cc)
target_link_libraries(suite_fuzz PRIVATE gd_render yaml-cpp fmt::fmt
                      nlohmann_json::nlohmann_json TBB::tbb opencv::imgproc opencv::core)
