# docs/ — the documentation site and the man page (issue 24), by scripts/docs.sh: the pages
# generated from the program (scripts/gen-docs.py) into docs/_generated/ (git-ignored), then
# Sphinx with warnings as errors into BUILD/docs/html and BUILD/docs/man (docs/conf.py).
#   cmake --build BUILD --target docs      the site and the man page (not part of ALL: a page
#                                          with a warning must not break the program's build)
#   ctest -R docs_site                     the same, as a test (in the test command; "slow")
#   cmake --install BUILD                  installs share/man/man1/stringimpact.1 once built
# Sphinx and myst-parser are Debian's (python3-sphinx, python3-myst-parser; scripts/setup.sh),
# run by STRINGIMPACT_DOCS_PYTHON (default /usr/bin/python3, the Python the module is built for:
# the API page is autodoc of the module in BUILD/python).
if(EXISTS /usr/bin/python3)
  set(_docs_python_default /usr/bin/python3)
else()
  set(_docs_python_default python3)
endif()
set(STRINGIMPACT_DOCS_PYTHON ${_docs_python_default} CACHE STRING
  "The Python that runs Sphinx for the docs (needs sphinx and myst_parser)")

execute_process(COMMAND ${STRINGIMPACT_DOCS_PYTHON} -c "import sphinx, myst_parser"
  RESULT_VARIABLE _no_sphinx OUTPUT_QUIET ERROR_QUIET)
if(NOT _no_sphinx EQUAL 0)
  message(STATUS "stringimpact: Sphinx or myst-parser not found for ${STRINGIMPACT_DOCS_PYTHON}: "
                 "the target docs and the test docs_site will fail (scripts/setup.sh installs "
                 "python3-sphinx python3-myst-parser)")
endif()

set(_docs_env
  STRINGIMPACT_CLI=$<TARGET_FILE:stringimpact>
  STRINGIMPACT_PYTHONPATH=${PROJECT_BINARY_DIR}/python
  STRINGIMPACT_DOCS_PYTHON=${STRINGIMPACT_DOCS_PYTHON})

add_custom_target(docs
  COMMAND ${CMAKE_COMMAND} -E env ${_docs_env}
          bash ${PROJECT_SOURCE_DIR}/scripts/docs.sh ${PROJECT_BINARY_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Building the documentation: ${PROJECT_BINARY_DIR}/docs/html, docs/man"
  USES_TERMINAL VERBATIM)
add_dependencies(docs stringimpact)
if(TARGET stringimpact_python)
  add_dependencies(docs stringimpact_python)
endif()

# The site with warnings as errors, and the man page after it (docs.sh checks it is there).
# Only where the Python module is built (not in the sanitizer build: python/CMakeLists.txt):
# the API page needs it. A missing Sphinx fails the test, it does not skip it.
if(TARGET stringimpact_python)
  add_test(NAME docs_site COMMAND ${CMAKE_COMMAND} -E env ${_docs_env}
    bash ${PROJECT_SOURCE_DIR}/scripts/docs.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(docs_site PROPERTIES LABELS "docs;slow" TIMEOUT 300)
endif()

# stringimpact(1), when it has been built (the target docs or the test docs_site).
include(GNUInstallDirs)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/man/stringimpact.1
  DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 OPTIONAL)
install(CODE "
  if(NOT EXISTS \"${CMAKE_CURRENT_BINARY_DIR}/man/stringimpact.1\")
    message(STATUS \"stringimpact: no man page to install: build it first (cmake --build \"
                   \"${PROJECT_BINARY_DIR} --target docs)\")
  endif()")

# CITATION.cff's version is the project's (project(... VERSION), the one source for CMake, the
# CLI's --version and Python's __version__).
add_test(NAME citation_version COMMAND ${CMAKE_COMMAND} -E env
  bash -c "grep -qx 'version: ${PROJECT_VERSION}' '${PROJECT_SOURCE_DIR}/CITATION.cff' || { echo \"CITATION.cff: no line 'version: ${PROJECT_VERSION}'\"; exit 1; }")
set_tests_properties(citation_version PROPERTIES LABELS "docs")
