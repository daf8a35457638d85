# app/tests/plugins — the plugins of the test `plugins` (app/tests/plugins_test.sh; issue 25),
# MODULE libraries in this build directory, built with stringimpact_add_plugin like a user's:
#   libtest_plugin_CASE.so   test_plugin_solvers.cpp (compiled once, an object library) and
#                            case_entry.cpp naming CASE (the cases: test_plugin_solvers.cpp)
#   libtest_plugin_good2.so  the good case again, VERSION 2.0 (another build of the same plugin)
#   libtest_plugin_abi.so, libtest_plugin_version.so
#                            test_plugin_solvers.cpp compiled for plugin ABI 999 and for
#                            stringimpact 0.0.0-other (the loader refuses both)
#   libtest_plugin_no_entry.so  a shared library without the entry point
#   libtest_plugin_h0_euler.so  examples/out-of-tree-solver's h0-euler, as that example builds
#                            it against the installed package (the test `package`)
add_library(test_plugin_solvers OBJECT test_plugin_solvers.cpp)
target_link_libraries(test_plugin_solvers PRIVATE stringimpact::plugin)
set_target_properties(test_plugin_solvers PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

set(STRINGIMPACT_TEST_PLUGINS "")
# (The descriptor is in the object library, compiled once: their own version is the
# object library's: "unversioned".)
foreach(c good throws moc noname order none nonfinite solvethrows)
  stringimpact_add_plugin(test_plugin_${c} SOURCES case_entry.cpp
    $<TARGET_OBJECTS:test_plugin_solvers>)
  target_compile_definitions(test_plugin_${c} PRIVATE TEST_PLUGIN_CASE="${c}")
  list(APPEND STRINGIMPACT_TEST_PLUGINS test_plugin_${c})
endforeach()

# The good plugin's solver again, as another build of it (version 2.0): a sweep made with
# the one must refuse to resume or merge with the other.
stringimpact_add_plugin(test_plugin_good2 VERSION 2.0 SOURCES case_entry.cpp
  test_plugin_solvers.cpp)
target_compile_definitions(test_plugin_good2 PRIVATE TEST_PLUGIN_CASE="good")
list(APPEND STRINGIMPACT_TEST_PLUGINS test_plugin_good2)

stringimpact_add_plugin(test_plugin_abi SOURCES case_entry.cpp test_plugin_solvers.cpp)
target_compile_definitions(test_plugin_abi PRIVATE TEST_PLUGIN_CASE="good" STRINGIMPACT_PLUGIN_ABI=999)
# Not stringimpact::plugin (its STRINGIMPACT_PLUGIN_VERSION is the package's): by hand.
add_library(test_plugin_version MODULE case_entry.cpp test_plugin_solvers.cpp)
target_link_libraries(test_plugin_version PRIVATE stringimpact::core)
target_compile_definitions(test_plugin_version PRIVATE TEST_PLUGIN_CASE="good"
  STRINGIMPACT_PLUGIN_VERSION="0.0.0-other")
set_target_properties(test_plugin_version PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
add_library(test_plugin_no_entry MODULE no_entry.cpp)

set(_example ${PROJECT_SOURCE_DIR}/examples/out-of-tree-solver)
stringimpact_add_plugin(test_plugin_h0_euler VERSION 1.0 SOURCES ${_example}/h0_euler_plugin.cpp
  ${_example}/h0_euler.cpp)
target_include_directories(test_plugin_h0_euler PRIVATE ${_example})

list(APPEND STRINGIMPACT_TEST_PLUGINS test_plugin_abi test_plugin_version test_plugin_no_entry
  test_plugin_h0_euler)
# `ninja test_plugins`: all of them.
add_custom_target(test_plugins DEPENDS ${STRINGIMPACT_TEST_PLUGINS})
