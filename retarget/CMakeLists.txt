# The offline reasoner's rules are data (data/taxonomy_rules.yaml), compiled in
# so the binary needs no install tree; CMake re-runs when the file changes.
set(_rules "${CMAKE_CURRENT_SOURCE_DIR}/data/taxonomy_rules.yaml")
file(READ "${_rules}" _rules_text)
string(FIND "${_rules_text}" ")gdrules\"" _clash)
if(NOT _clash EQUAL -1)
  message(FATAL_ERROR "${_rules} contains the raw-string terminator ')gdrules\"'")
endif()
set(_rules_source "${CMAKE_CURRENT_BINARY_DIR}/taxonomy_rules_data.cc")
file(WRITE "${_rules_source}.tmp"
     "// Generated from retarget/data/taxonomy_rules.yaml by retarget/CMakeLists.txt.\n"
     "namespace gd::retarget::internal {\nextern const char* const kTaxonomyRulesYaml;\n"
     "const char* const kTaxonomyRulesYaml = R\"gdrules(${_rules_text})gdrules\";\n}\n")
file(COPY_FILE "${_rules_source}.tmp" "${_rules_source}" ONLY_IF_DIFFERENT)
file(REMOVE "${_rules_source}.tmp")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_rules}")

gd_add_module(retarget
  SOURCES ${_rules_source}
  DEPS gd_assets
  PRIVATE_DEPS NLopt::nlopt embree fmt::fmt yaml-cpp)
