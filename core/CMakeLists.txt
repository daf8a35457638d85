add_library(stringimpact_core
  scene.cpp
  contact.cpp
  report.cpp
  units.cpp
  numerics/fftw_mutex.cpp
)
add_library(stringimpact::core ALIAS stringimpact_core)
target_include_directories(stringimpact_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
target_link_libraries(stringimpact_core
  PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen)
# toml++ in its header-only mode (Debian's CMake target forces the shared library): the
# CLI links statically, which saves milliseconds of dynamic loading on every run.
get_target_property(_toml_inc tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
if(_toml_inc)
  target_include_directories(stringimpact_core PRIVATE ${_toml_inc})
endif()
set_source_files_properties(scene.cpp PROPERTIES COMPILE_DEFINITIONS "TOML_HEADER_ONLY=1")

add_executable(core_tests tests/scene_test.cpp)
target_link_libraries(core_tests PRIVATE stringimpact::core GTest::gtest_main)
gtest_discover_tests(core_tests)

# The scene schema (scene_schema(), the source of `stringimpact keys` and the docs' scene-key
# table) against the parser: every key accepted and read, defaults, required keys, unknown ones.
add_executable(scene_schema_tests tests/scene_schema_test.cpp)
target_link_libraries(scene_schema_tests PRIVATE stringimpact::core GTest::gtest_main)
gtest_discover_tests(scene_schema_tests TEST_PREFIX "scene_schema." PROPERTIES LABELS "scene")

# The report's guards: printable user strings, the tolerance fields. (The output directory
# and gnuplot are the application's: app/tests/output_test.cpp, output_tests.)
add_executable(report_tests tests/report_test.cpp)
target_link_libraries(report_tests PRIVATE stringimpact::core GTest::gtest_main)
gtest_discover_tests(report_tests PROPERTIES LABELS "report")

# The driver on a toy discretisation with a known error expansion.
add_executable(driver_tests numerics/tests/driver_test.cpp)
target_link_libraries(driver_tests PRIVATE stringimpact::core GTest::gtest_main)
gtest_discover_tests(driver_tests PROPERTIES LABELS "driver")
