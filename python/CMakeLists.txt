# python/ — the Python module `stringimpact` (issue 13): the C++ extension stringimpact._core
# (pybind11, module.cpp) and the pure-Python package (stringimpact/), both in build/python/:
#   PYTHONPATH=build/python /usr/bin/python3 -c 'import stringimpact'
# Built only when pybind11 is found (scripts/setup.sh installs it); the ctest test `python`
# then runs the pytest suite in python/tests with that PYTHONPATH. It is registered whenever
# pytest is there, so that a missing module fails it rather than skips it.
# The Python: Python_EXECUTABLE (default /usr/bin/python3, Debian's, where python3-numpy,
# python3-pytest and python3-distributed install).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
# Not in the sanitizer build: an ASan-instrumented extension cannot be loaded into an
# uninstrumented python3 (the ASan runtime must come first; .ci/run's second pass failed so).
if(STRINGIMPACT_SANITIZE)
  message(STATUS "stringimpact: sanitizer build: the Python module and its test are left out")
  return()
endif()
find_package(pybind11 CONFIG QUIET)

set(STRINGIMPACT_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
set(package_files __init__.py __init__.pyi py.typed)

if(pybind11_FOUND)
  message(STATUS "stringimpact: building the Python module for ${Python_EXECUTABLE}")
  pybind11_add_module(stringimpact_python NO_EXTRAS module.cpp)  # no LTO: its warnings are not ours
  # pybind11's headers are SYSTEM includes (pybind11::headers is imported): -Wall -Wextra
  # apply to our code only.
  # stringimpact::plugins: the plugin loader (app/plugins.hpp): si.load_plugin,
  # STRINGIMPACT_PLUGINS on import. The module is a shared object in a dynamically linked
  # python3, so it can host plugins (app/plugin.hpp: one C and C++ runtime).
  target_link_libraries(stringimpact_python PRIVATE stringimpact::registry stringimpact::critical
    stringimpact::plugins)
  # stringimpact.__version__: the same string as the CLI's --version (one source: project()).
  target_compile_definitions(stringimpact_python PRIVATE STRINGIMPACT_VERSION="${PROJECT_VERSION}")
  set_target_properties(stringimpact_python PROPERTIES OUTPUT_NAME _core
    LIBRARY_OUTPUT_DIRECTORY ${STRINGIMPACT_PYTHON_DIR}/stringimpact)
  foreach(f IN LISTS package_files)
    add_custom_command(OUTPUT ${STRINGIMPACT_PYTHON_DIR}/stringimpact/${f}
      COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/stringimpact/${f}
              ${STRINGIMPACT_PYTHON_DIR}/stringimpact/${f}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stringimpact/${f})
    list(APPEND copied ${STRINGIMPACT_PYTHON_DIR}/stringimpact/${f})
  endforeach()
  add_custom_target(stringimpact_python_package ALL DEPENDS ${copied})
  add_dependencies(stringimpact_python stringimpact_python_package)
  # cmake --install: PREFIX/lib/python3/dist-packages/stringimpact (Debian's site directory
  # for /usr; elsewhere put PREFIX/lib/python3/dist-packages on PYTHONPATH).
  install(TARGETS stringimpact_python LIBRARY DESTINATION lib/python3/dist-packages/stringimpact)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/stringimpact/ DESTINATION
    lib/python3/dist-packages/stringimpact FILES_MATCHING PATTERN "*.py" PATTERN "*.pyi"
    PATTERN "py.typed")
else()
  message(STATUS "stringimpact: pybind11 not found: the Python module is not built")
endif()

# The tests: whenever pybind11 or pytest is installed (a missing module is a failure).
# tests/test_plugins.py loads the test plugins of app/tests/plugins (built with the rest:
# STRINGIMPACT_TEST_PLUGIN_DIR), in a pytest process of its own so that the other tests see
# the built-in solvers only.
set(python_for_tests ${Python_EXECUTABLE})
if(NOT python_for_tests)
  set(python_for_tests python3)
endif()
execute_process(COMMAND ${python_for_tests} -c "import pytest" RESULT_VARIABLE no_pytest
  OUTPUT_QUIET ERROR_QUIET)
if(pybind11_FOUND OR no_pytest EQUAL 0)
  add_test(NAME python COMMAND ${python_for_tests} -m pytest -q -p no:cacheprovider
    ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python PROPERTIES LABELS "python;slow" TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${STRINGIMPACT_PYTHON_DIR};STRINGIMPACT_CLI=$<TARGET_FILE:stringimpact>;STRINGIMPACT_SOURCE_DIR=${PROJECT_SOURCE_DIR};STRINGIMPACT_TEST_PLUGIN_DIR=${PROJECT_BINARY_DIR}/app/tests/plugins")
endif()

# Every examples/python/*.py, run as a user would: in a temporary directory, with
# MPLBACKEND=Agg; a missing matplotlib (scripts/setup.sh installs python3-matplotlib) fails it.
if(pybind11_FOUND)
  add_test(NAME python_examples COMMAND ${python_for_tests}
    ${CMAKE_CURRENT_SOURCE_DIR}/tests/examples_run.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_examples PROPERTIES LABELS "python;slow" TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${STRINGIMPACT_PYTHON_DIR};MPLBACKEND=Agg")
endif()

# `pip install --no-build-isolation --target T .` from the repository (pyproject.toml and
# setup.py at the top), then `import stringimpact` from T alone. Its CMake build
# takes the module from this build (STRINGIMPACT_CMAKE_BUILD_DIR, setup.py): the pip step itself
# is tested, not a second compile of the project.
if(pybind11_FOUND)
  add_test(NAME python_pip COMMAND ${python_for_tests}
    ${CMAKE_CURRENT_SOURCE_DIR}/tests/pip_install_run.py ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/pip ${PROJECT_BINARY_DIR})
  set_tests_properties(python_pip PROPERTIES LABELS "python;slow" TIMEOUT 1800)
endif()
