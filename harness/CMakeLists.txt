gd_add_module(harness
  DEPS gd_assets gd_retarget gd_metrics gd_render gd_results gd_benchmarks yaml-cpp
       nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt TBB::tbb opencv::imgproc opencv::core)

execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE GD_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GD_GIT_COMMIT)
  set(GD_GIT_COMMIT unknown)
endif()
set_source_files_properties(runner.cc PROPERTIES COMPILE_DEFINITIONS GD_GIT_COMMIT="${GD_GIT_COMMIT}")

# Kinematic grasp planning the methods and the benchmarks share.
add_subdirectory(planning)
# Methods and benchmark kinds, one file each, registered by name: object
# libraries, so that every registrar is linked into the programs that use them.
add_subdirectory(methods)
add_subdirectory(benchmarks)
# The command line lives in its own folder so CLI11 compiles in one file only.
add_subdirectory(cli)
