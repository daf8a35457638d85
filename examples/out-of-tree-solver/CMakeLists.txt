# examples/out-of-tree-solver — a solver of your own against the installed stringimpact
# package: nothing of the source tree, only find_package (CMAKE_PREFIX_PATH = the prefix of
# `cmake --install BUILD --prefix P`).
cmake_minimum_required(VERSION 3.20)
project(stringimpact_out_of_tree_solver VERSION 1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STRINGIMPACT_EXAMPLE_WERROR "Build with -Wall -Wextra -Werror" OFF)
if(STRINGIMPACT_EXAMPLE_WERROR)
  add_compile_options(-Wall -Wextra -Werror)
endif()

find_package(stringimpact CONFIG REQUIRED)
find_package(GTest REQUIRED)

# The solver: one translation unit, against the installed headers ("core/numerics/driver.hpp" …).
add_library(h0_euler STATIC h0_euler.cpp)
target_include_directories(h0_euler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h0_euler PUBLIC stringimpact::registry stringimpact::conformance)

# The program: registers it, runs the conformance suite, compares with `analytic`.
add_executable(h0_euler_demo main.cpp)
target_link_libraries(h0_euler_demo PRIVATE h0_euler)

add_executable(h0_euler_tests h0_euler_test.cpp)
target_link_libraries(h0_euler_tests PRIVATE h0_euler stringimpact::critical GTest::gtest_main)

# The same solver as a plugin (issue 25): libh0_euler_plugin.so, for
# `stringimpact --plugin build/libh0_euler_plugin.so run --solver h0-euler …`. Its own build of
# h0_euler.cpp: the static library above links stringimpact::registry, which a plugin must not.
stringimpact_add_plugin(h0_euler_plugin SOURCES h0_euler_plugin.cpp h0_euler.cpp)
target_include_directories(h0_euler_plugin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

enable_testing()
include(GoogleTest)
gtest_discover_tests(h0_euler_tests)
add_test(NAME h0_euler_demo COMMAND h0_euler_demo)
