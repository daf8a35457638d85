cmake_minimum_required(VERSION 3.20)
project(stringimpact VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STRINGIMPACT_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(STRINGIMPACT_WERROR "Treat warnings as errors" OFF)
option(STRINGIMPACT_BENCH "Build the benchmarks (bench/)" ON)  # .ci/run's sanitizer build: OFF
# The libFuzzer target fuzz/scene_fuzzer (clang only; scripts/fuzz.sh). The fuzz regression
# test (fuzz_regression_tests) is built either way.
option(STRINGIMPACT_FUZZ "Build the libFuzzer target for the scene parser (needs clang)" OFF)
if(STRINGIMPACT_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STRINGIMPACT_FUZZ needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++, or run scripts/fuzz.sh")
endif()

add_compile_options(-Wall -Wextra)
# The libraries are linked into the Python module (python/) too: a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(STRINGIMPACT_WERROR)
  add_compile_options(-Werror)
endif()
if(STRINGIMPACT_SANITIZE)
  # -fno-sanitize-recover=all: a UBSan report ends the process, so that it fails the test.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(GTest REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
# stringimpact::fftw3 — the static archive where there is one (Debian's -dev package has
# it), so that the CLI can link statically; otherwise what pkg-config found.
find_library(FFTW3_STATIC_LIBRARY NAMES libfftw3.a HINTS ${FFTW3_LIBRARY_DIRS})
add_library(stringimpact_fftw3 INTERFACE)
add_library(stringimpact::fftw3 ALIAS stringimpact_fftw3)
# Installed (cmake/install.cmake), it is what the consumer's pkg-config finds, looked up
# again by the package config: no path of this machine is baked into the package.
if(FFTW3_STATIC_LIBRARY)
  target_include_directories(stringimpact_fftw3 INTERFACE $<BUILD_INTERFACE:${FFTW3_INCLUDE_DIRS}>)
  target_link_libraries(stringimpact_fftw3 INTERFACE $<BUILD_INTERFACE:${FFTW3_STATIC_LIBRARY}>
    $<BUILD_INTERFACE:m>)
else()
  target_link_libraries(stringimpact_fftw3 INTERFACE $<BUILD_INTERFACE:PkgConfig::FFTW3>)
endif()
target_link_libraries(stringimpact_fftw3 INTERFACE $<INSTALL_INTERFACE:PkgConfig::stringimpact_fftw3>)

enable_testing()
include(GoogleTest)

# stringimpact_test_labels(TARGET LABELS l1;l2... [SLOW test...]): the labels of the tests that
# gtest_discover_tests found in TARGET, plus "slow" on the tests named (ctest names without
# "  # GetParam() = ...", e.g. "Betas/BoundedContacts.MocFollowsEveryContactOfTheMethodOfSteps/10").
# "slow": over 10 s under the sanitizers; .ci/run's sanitizer pass runs `ctest -LE slow`. Set
# from a ctest include file because gtest_discover_tests (CMake 3.25) keeps only the first of
# several LABELS; names that no longer exist are ignored. Call after gtest_discover_tests.
function(stringimpact_test_labels target)
  cmake_parse_arguments(arg "" "" "LABELS;SLOW" ${ARGN})
  set(slow "")
  foreach(t IN LISTS arg_SLOW)
    string(APPEND slow " [==[${t}]==]")
  endforeach()
  set(slow_labels ${arg_LABELS} slow)
  set(file "${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake")
  file(WRITE "${file}" "set(_slow${slow})
foreach(_t IN LISTS ${target}_TESTS)
  string(REGEX REPLACE \"  # GetParam\\\\(\\\\) = .*\" \"\" _n \"\${_t}\")
  list(FIND _slow \"\${_n}\" _i)
  if(_i GREATER -1)
    set_tests_properties(\"\${_t}\" PROPERTIES LABELS [==[${slow_labels}]==])
  elseif(NOT [==[${arg_LABELS}]==] STREQUAL \"\")
    set_tests_properties(\"\${_t}\" PROPERTIES LABELS [==[${arg_LABELS}]==])
  endif()
endforeach()
")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${file}")
endfunction()

# stringimpact_add_plugin() (issue 25): the same function the installed package exports; the
# test plugins (app/tests/plugins) use it.
include(cmake/stringimpact_plugin.cmake)

add_subdirectory(core)
add_subdirectory(validation)
add_subdirectory(convolution)
add_subdirectory(characteristics)
add_subdirectory(spectral)
add_subdirectory(fd)
add_subdirectory(app)
add_subdirectory(python)
add_subdirectory(docs)  # the site and the man page: target docs, test docs_site (after python/)
if(STRINGIMPACT_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)
add_subdirectory(examples)  # the notebooks' and the pages' tests (examples/CMakeLists.txt)

# The layers (scripts/check-layers.py): no include runs upward (core below the solver folders,
# the exact solutions below the conformance suite, the front ends above them all); each
# violation is printed as file:line.
add_test(NAME layers COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-layers.py
  ${PROJECT_SOURCE_DIR})
set_tests_properties(layers PROPERTIES LABELS "layers")

# `cmake --install BUILD --prefix P`: headers, libraries, the CLI and the CMake package
# (find_package(stringimpact CONFIG)); the ctest test `package` builds
# examples/out-of-tree-solver against it. Last, so that it sees every library target.
include(cmake/install.cmake)
