# One libFuzzer program per <reader>_fuzz.cc, each feeding its input to one
# reader of outside bytes; scripts/fuzz.sh builds and runs them.
file(GLOB targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
foreach(source ${targets})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE gd_assets gd_metrics gd_results)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
