# cmake/install.cmake — the installed package (issue 10, "Installable").
#
# `cmake --install BUILD --prefix P` puts
#   P/include/stringimpact/<folder>/*.hpp    the public headers, in the source layout, so that
#                                            `#include "core/solver.hpp"` resolves with
#                                            P/include/stringimpact on the include path
#   P/lib/libstringimpact_<name>.a           the static libraries
#   P/bin/stringimpact                       the command-line program
#   P/bin/stringimpact-plugins               its dynamic companion, which runs the plugins
#                                            (STRINGIMPACT_FAST_START, app/CMakeLists.txt)
#   P/lib/cmake/stringimpact/                stringimpactConfig.cmake, its version file and
#                                            the exported targets
# and `find_package(stringimpact CONFIG REQUIRED)` (CMAKE_PREFIX_PATH=P) gives the targets
# stringimpact::core, ::characteristics, ::spectral, ::convolution, ::validation, ::registry,
# ::output, ::critical, ::fftw3, ::plugin (what a plugin links), ::plugins (the loader) and, when
# they are part of the build, ::conformance, ::validate and ::fd; and the function
# stringimpact_add_plugin() (cmake/stringimpact_plugin.cmake).
# Included last from the top-level CMakeLists.txt, so that every library target exists.

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(STRINGIMPACT_INSTALL_INCLUDEDIR include/stringimpact)  # = the INSTALL_INTERFACE dirs
set(STRINGIMPACT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/stringimpact)

# exported name : target : header folder. The optional ones are installed when they exist.
set(_si_libraries
  core:stringimpact_core:core
  characteristics:stringimpact_characteristics:characteristics
  spectral:stringimpact_spectral:spectral
  convolution:stringimpact_convolution:convolution
  validation:stringimpact_validation:validation
  registry:stringimpact_registry:app
  output:stringimpact_output:app
  critical:stringimpact_critical:app
  conformance:stringimpact_conformance:validation
  validate:stringimpact_validate:app
  fd:stringimpact_fd:fd
  plugin:stringimpact_plugin:app
  plugins:stringimpact_plugins:app)

set(_si_targets stringimpact_fftw3)
set_target_properties(stringimpact_fftw3 PROPERTIES EXPORT_NAME fftw3)
set(_si_folders "")
foreach(_entry IN LISTS _si_libraries)
  string(REPLACE ":" ";" _entry "${_entry}")
  list(GET _entry 0 _name)
  list(GET _entry 1 _target)
  list(GET _entry 2 _folder)
  if(NOT TARGET ${_target})
    continue()
  endif()
  set_target_properties(${_target} PROPERTIES EXPORT_NAME ${_name})
  # A library whose include line is the plain source directory (the line the folders had
  # before the package) gets the build/install pair, so that it does not break the export.
  get_target_property(_inc ${_target} INTERFACE_INCLUDE_DIRECTORIES)
  if(_inc)
    list(FIND _inc "${PROJECT_SOURCE_DIR}" _at)
    if(_at GREATER -1)
      list(REMOVE_ITEM _inc "${PROJECT_SOURCE_DIR}")
      list(APPEND _inc "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>"
        "$<INSTALL_INTERFACE:${STRINGIMPACT_INSTALL_INCLUDEDIR}>")
      set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_inc}")
    endif()
  endif()
  list(APPEND _si_targets ${_target})
  list(APPEND _si_folders ${_folder})
endforeach()
list(REMOVE_DUPLICATES _si_folders)

install(TARGETS ${_si_targets} EXPORT stringimpactTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS stringimpact RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(STRINGIMPACT_PLUGIN_HOST)  # P/bin/stringimpact-plugins: it runs the plugins (app/CMakeLists.txt)
  install(TARGETS ${STRINGIMPACT_PLUGIN_HOST} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The headers of every installed library's folder (tests/ is not installed).
foreach(_folder IN LISTS _si_folders)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_folder}/
    DESTINATION ${STRINGIMPACT_INSTALL_INCLUDEDIR}/${_folder}
    FILES_MATCHING PATTERN "*.hpp" PATTERN "tests" EXCLUDE)
endforeach()

install(EXPORT stringimpactTargets NAMESPACE stringimpact::
  DESTINATION ${STRINGIMPACT_INSTALL_CMAKEDIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/stringimpactConfig.cmake.in
  ${PROJECT_BINARY_DIR}/stringimpactConfig.cmake
  INSTALL_DESTINATION ${STRINGIMPACT_INSTALL_CMAKEDIR})
# 0.x: a minor version may break the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/stringimpactConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/stringimpactConfig.cmake
  ${PROJECT_BINARY_DIR}/stringimpactConfigVersion.cmake
  ${CMAKE_CURRENT_LIST_DIR}/stringimpact_plugin.cmake
  DESTINATION ${STRINGIMPACT_INSTALL_CMAKEDIR})

# The package cannot rot: install this build into a temporary prefix, build
# examples/out-of-tree-solver against it (same compiler, generator, build type and sanitizer
# flags) and run its ctest. ~30 s, most of it the example's build.
set(_si_example_args
  -G "${CMAKE_GENERATOR}"
  -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
  -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE})
if(CMAKE_MAKE_PROGRAM)
  list(APPEND _si_example_args -DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM})
endif()
if(STRINGIMPACT_SANITIZE)
  list(APPEND _si_example_args
    "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()
if(CMAKE_BUILD_TYPE)
  string(TOUPPER "${CMAKE_BUILD_TYPE}" _si_bt)
  list(APPEND _si_example_args "-DCMAKE_CXX_FLAGS_${_si_bt}=${CMAKE_CXX_FLAGS_${_si_bt}}")
endif()
add_test(NAME package COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/package_test.sh
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/examples/out-of-tree-solver ${_si_example_args})
set_tests_properties(package PROPERTIES LABELS "package;slow" TIMEOUT 600)
