# cmake/stringimpact_plugin.cmake — stringimpact_add_plugin(), for solvers that the installed
# `stringimpact` loads at run time (issue 25; the ABI and the design: app/plugin.hpp).
# Installed with the package and included by stringimpactConfig.cmake, so that after
# find_package(stringimpact) a project writes
#
#   stringimpact_add_plugin(my_solver_plugin [VERSION 1.2] SOURCES plugin.cpp my_solver.cpp
#                           [LIBRARIES other-targets...])
#
# and gets a MODULE library (libmy_solver_plugin.so) for `stringimpact --plugin PATH` and
# STRINGIMPACT_PLUGINS: position-independent, C++20, every symbol hidden but the entry point
# that STRINGIMPACT_PLUGIN defines (-fvisibility=hidden, and --exclude-libs,ALL for what it
# takes from static libraries), linked with stringimpact::plugin (the headers, core, and
# STRINGIMPACT_PLUGIN_VERSION = the package's version, which the loader checks), and
# STRINGIMPACT_PLUGIN_OWN_VERSION = VERSION (default: the calling project's PROJECT_VERSION,
# else "unversioned"), the plugin's own version that sweep manifests and run records carry
# beside the library's digest. Undefined
# symbols are an error when it is linked (GNU), not when it is loaded.
#
# A plugin must not link stringimpact::registry: the registry is the host's (the plugin would
# register into a copy that nobody sees); its solvers go through the PluginRegistrar.
function(stringimpact_add_plugin name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "VERSION" "SOURCES;LIBRARIES")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "stringimpact_add_plugin(${name}): unknown arguments ${arg_UNPARSED_ARGUMENTS}"
      " (usage: stringimpact_add_plugin(NAME [VERSION V] SOURCES src... [LIBRARIES lib...]))")
  endif()
  if(NOT arg_SOURCES)
    message(FATAL_ERROR "stringimpact_add_plugin(${name}): no SOURCES")
  endif()
  foreach(lib IN LISTS arg_LIBRARIES)
    if(lib MATCHES "^stringimpact(::|_)(registry|validate|critical)$")
      message(FATAL_ERROR "stringimpact_add_plugin(${name}): a plugin must not link ${lib}: "
        "the registry is the host's (register the solvers with the PluginRegistrar, app/plugin.hpp)")
    endif()
  endforeach()
  add_library(${name} MODULE ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE stringimpact::plugin ${arg_LIBRARIES})
  set(own_version "${arg_VERSION}")
  if(own_version STREQUAL "" AND NOT "${PROJECT_VERSION}" STREQUAL "")
    set(own_version "${PROJECT_VERSION}")
  endif()
  if(NOT own_version STREQUAL "")
    if(NOT own_version MATCHES "^[A-Za-z0-9._+-]+$")
      message(FATAL_ERROR "stringimpact_add_plugin(${name}): VERSION '${own_version}': letters, "
        "digits and . _ + - only")
    endif()
    target_compile_definitions(${name} PRIVATE STRINGIMPACT_PLUGIN_OWN_VERSION="${own_version}")
  endif()
  set_target_properties(${name} PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_link_options(${name} PRIVATE "LINKER:--exclude-libs,ALL")
  endif()
  # GNU links the sanitizer runtimes into shared objects too, so -fsanitize builds pass this;
  # clang does not (its ASan plugin's __asan_* symbols come from the host).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_link_options(${name} PRIVATE "LINKER:--no-undefined")
  endif()
endfunction()
