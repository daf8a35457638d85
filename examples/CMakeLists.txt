# examples/ — the tests of the example notebooks and of the pages' blocks (issue 24).
# (examples/python/*.py are run by python/'s test `python_examples`; examples/out-of-tree-solver
# is a project of its own, built against an install by the test `package`.)
#
#   notebook_impact, notebook_seed_figure, notebook_dask_sweep  (labels notebooks, slow)
#       examples/notebooks/NAME.ipynb executed by nbconvert (Debian's jupyter-nbconvert and
#       python3-ipykernel) into BUILD/examples/notebooks/, with the module from BUILD/python
#       and MPLBACKEND=Agg; an error in a cell fails the test. The kernel is a "python3"
#       kernelspec written here (BUILD/examples/jupyter, first on JUPYTER_PATH) that runs
#       Python_EXECUTABLE (default /usr/bin/python3, where NumPy and matplotlib are), not
#       whatever python3 PATH finds first or a user's own kernelspec of that name.
#   notebooks_current  (label notebooks)
#       examples/notebooks/generate.py --check: the stored notebooks hold no outputs and are
#       what generate.py writes.
#   doctest_docs_selftest  (label docs)
#       scripts/tests/test_doctest_docs.py (pytest): the comparison logic of
#       scripts/doctest-docs.py and whole runs on scripts/tests/fixtures/*.md.
#   docs_blocks  (labels docs, slow)
#       scripts/doctest-docs.py on README.md and docs/: every console, python and shell block
#       run in a scratch directory, the output compared with the page's (the convention: the
#       script's docstring).
# All need the Python module (not built in the sanitizer build, or without pybind11).

if(NOT TARGET stringimpact_python)
  message(STATUS "stringimpact: no Python module: the notebook and doc-block tests are left out")
  return()
endif()

if(DEFINED Python_EXECUTABLE)
  set(examples_python ${Python_EXECUTABLE})
elseif(EXISTS /usr/bin/python3)
  set(examples_python /usr/bin/python3)
else()
  set(examples_python python3)
endif()

set(module_dir ${PROJECT_BINARY_DIR}/python)
set(notebook_out ${CMAKE_CURRENT_BINARY_DIR}/notebooks)
set(jupyter_dir ${CMAKE_CURRENT_BINARY_DIR}/jupyter)

# The kernel nbconvert starts: this Python, explicitly.
file(WRITE ${jupyter_dir}/kernels/python3/kernel.json "{
  \"argv\": [\"${examples_python}\", \"-m\", \"ipykernel_launcher\", \"-f\", \"{connection_file}\"],
  \"display_name\": \"Python 3 (stringimpact tests)\",
  \"language\": \"python\"
}
")

# IPYTHONDIR and JUPYTER_CONFIG_DIR in the build tree: no user profile or config applies.
set(notebook_env
  "PYTHONPATH=${module_dir}"
  "MPLBACKEND=Agg"
  "JUPYTER_PATH=${jupyter_dir}"
  "JUPYTER_CONFIG_DIR=${CMAKE_CURRENT_BINARY_DIR}/jupyter-config"
  "IPYTHONDIR=${CMAKE_CURRENT_BINARY_DIR}/ipython"
  "PYDEVD_DISABLE_FILE_VALIDATION=1")

foreach(nb impact seed_figure dask_sweep)
  add_test(NAME notebook_${nb}
    COMMAND ${examples_python} -m nbconvert --to notebook --execute
      --ExecutePreprocessor.kernel_name=python3 --ExecutePreprocessor.timeout=300
      --output-dir ${notebook_out}
      ${CMAKE_CURRENT_SOURCE_DIR}/notebooks/${nb}.ipynb)
  set_tests_properties(notebook_${nb} PROPERTIES LABELS "notebooks;slow" TIMEOUT 600
    ENVIRONMENT "${notebook_env}")
endforeach()

add_test(NAME notebooks_current
  COMMAND ${examples_python} ${CMAKE_CURRENT_SOURCE_DIR}/notebooks/generate.py --check)
set_tests_properties(notebooks_current PROPERTIES LABELS "notebooks" TIMEOUT 60)

add_test(NAME doctest_docs_selftest
  COMMAND ${examples_python} -m pytest -q -p no:cacheprovider
    ${PROJECT_SOURCE_DIR}/scripts/tests/test_doctest_docs.py)
set_tests_properties(doctest_docs_selftest PROPERTIES LABELS "docs" TIMEOUT 600
  ENVIRONMENT "DOCTEST_BUILD_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")

add_test(NAME docs_blocks
  COMMAND ${examples_python} ${PROJECT_SOURCE_DIR}/scripts/doctest-docs.py
    --build ${PROJECT_BINARY_DIR} --python ${examples_python} --timeout 120
    ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs)
set_tests_properties(docs_blocks PROPERTIES LABELS "docs;slow" TIMEOUT 1800
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
