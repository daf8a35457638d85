add_library(stringimpact_registry registry.cpp)
add_library(stringimpact::registry ALIAS stringimpact_registry)
target_include_directories(stringimpact_registry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stringimpact_registry PUBLIC stringimpact::core
  stringimpact::characteristics stringimpact::spectral stringimpact::validation)

add_executable(stringimpact main.cpp)
target_link_libraries(stringimpact PRIVATE stringimpact::registry CLI11::CLI11)
set_target_properties(stringimpact PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

target_compile_definitions(stringimpact PRIVATE STRINGIMPACT_VERSION="${PROJECT_VERSION}")

# The command-line contract: exit codes, stdout discipline, nothing written on error.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(cli PROPERTIES LABELS "cli")
