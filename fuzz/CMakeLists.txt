# fuzz/ — the scene parser under libFuzzer (issue 9). The harness (harness.cpp) judges one
# input; the regression test replays every saved input through it in the normal build, and
# the fuzz target (STRINGIMPACT_FUZZ=ON, clang; scripts/fuzz.sh) runs it under libFuzzer.

add_executable(fuzz_regression_tests tests/regression_test.cpp harness.cpp)
target_link_libraries(fuzz_regression_tests PRIVATE stringimpact::core GTest::gtest_main)
target_compile_definitions(fuzz_regression_tests PRIVATE
  STRINGIMPACT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(fuzz_regression_tests PROPERTIES LABELS "fuzz")

if(STRINGIMPACT_FUZZ)
  # The parser compiled into the target itself, instrumented for coverage (the rest of the
  # project is not built with -fsanitize=fuzzer). toml++ header-only, as in core/.
  add_executable(scene_fuzzer scene_fuzzer.cpp harness.cpp ${PROJECT_SOURCE_DIR}/core/scene.cpp)
  target_include_directories(scene_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  get_target_property(_fuzz_toml_inc tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  if(_fuzz_toml_inc)
    target_include_directories(scene_fuzzer PRIVATE ${_fuzz_toml_inc})
  endif()
  target_compile_definitions(scene_fuzzer PRIVATE TOML_HEADER_ONLY=1)
  set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  target_compile_options(scene_fuzzer PRIVATE ${_fuzz_flags})
  target_link_options(scene_fuzzer PRIVATE ${_fuzz_flags})
endif()
