# The Python module `gdbench` (docs/python.md), built with Debian's pybind11
# against Debian's python3: importable from build/python/, installed by
# `cmake --install` into <prefix>/lib/python3/dist-packages (Debian's path
# for python3 modules).
if(NOT PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Not whatever python3 comes first on PATH (a pyenv without NumPy): the
  # interpreter whose headers and site the module is for.
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(pybind11 2.10 CONFIG REQUIRED)
pybind11_add_module(gdbench_python gdbench_module.cc)
set_target_properties(gdbench_python PROPERTIES OUTPUT_NAME gdbench
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_include_directories(gdbench_python PRIVATE ${GD_INCLUDE_ROOT})
target_link_libraries(gdbench_python PRIVATE gd_retarget gd_metrics gd_results gd_assets fmt::fmt)
# The stubs beside the module, so that editors find them in the build tree too.
configure_file(gdbench.pyi ${CMAKE_BINARY_DIR}/python/gdbench.pyi COPYONLY)
set(GD_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the module, under the prefix")
install(TARGETS gdbench_python LIBRARY DESTINATION ${GD_PYTHON_INSTALL_DIR})
install(FILES gdbench.pyi DESTINATION ${GD_PYTHON_INSTALL_DIR})

if(GD_BUILD_TESTS)
  add_test(NAME python_module
           COMMAND ${PYTHON_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/tests
                   -t ${CMAKE_CURRENT_SOURCE_DIR}/tests -v)
  set_tests_properties(python_module PROPERTIES LABELS python TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GD_GDBENCH=$<TARGET_FILE:gdbench>;GD_SHARED_DIR=${GD_SHARED_DIR};GD_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
