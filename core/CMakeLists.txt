add_library(stringimpact_core
  scene.cpp
  contact.cpp
  report.cpp
)
add_library(stringimpact::core ALIAS stringimpact_core)
target_include_directories(stringimpact_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stringimpact_core
  PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE tomlplusplus::tomlplusplus)

add_executable(core_tests tests/scene_test.cpp)
target_link_libraries(core_tests PRIVATE stringimpact::core GTest::gtest_main)
gtest_discover_tests(core_tests)
