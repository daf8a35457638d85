add_library(stringimpact_registry registry.cpp)
add_library(stringimpact::registry ALIAS stringimpact_registry)
target_include_directories(stringimpact_registry PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
target_link_libraries(stringimpact_registry PUBLIC stringimpact::core
  stringimpact::characteristics stringimpact::spectral stringimpact::validation
  stringimpact::convolution stringimpact::fd)

# Plugins (issue 25; the ABI and the design: app/plugin.hpp). stringimpact::plugin is what a
# plugin links (stringimpact_add_plugin, cmake/stringimpact_plugin.cmake): the headers, core,
# and the version the loader checks. stringimpact::plugins is the host's loader
# (app/plugins.hpp), for the CLI and the Python module.
add_library(stringimpact_plugin INTERFACE)
add_library(stringimpact::plugin ALIAS stringimpact_plugin)
target_link_libraries(stringimpact_plugin INTERFACE stringimpact::core)
target_compile_definitions(stringimpact_plugin INTERFACE
  STRINGIMPACT_PLUGIN_VERSION="${PROJECT_VERSION}")
add_library(stringimpact_plugins plugins.cpp plugin_loader.cpp)
add_library(stringimpact::plugins ALIAS stringimpact_plugins)
target_include_directories(stringimpact_plugins PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
target_link_libraries(stringimpact_plugins PUBLIC stringimpact::registry
  PRIVATE stringimpact::plugin ${CMAKE_DL_LIBS})

# The output directory (atomic files, --force, the guards) and gnuplot: every verb that
# writes files (run, sweep, validate) and the libraries behind them.
add_library(stringimpact_output output.cpp plots.cpp)
add_library(stringimpact::output ALIAS stringimpact_output)
target_include_directories(stringimpact_output PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
# The pictures' one style, scripts/gp/style.gp, embedded in plots.cpp (the figure scripts load
# the same file): plot_style.inc in the build tree, remade when the file changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/gp/style.gp)
file(READ ${PROJECT_SOURCE_DIR}/scripts/gp/style.gp STRINGIMPACT_PLOT_STYLE)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/plot_style.inc.new
  "R\"STYLE(${STRINGIMPACT_PLOT_STYLE})STYLE\"\n")
file(COPY_FILE ${CMAKE_CURRENT_BINARY_DIR}/plot_style.inc.new ${CMAKE_CURRENT_BINARY_DIR}/plot_style.inc
  ONLY_IF_DIFFERENT)
target_include_directories(stringimpact_output PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(stringimpact_output PUBLIC stringimpact::core)
add_executable(output_tests tests/output_test.cpp)
target_link_libraries(output_tests PRIVATE stringimpact::output GTest::gtest_main)
gtest_discover_tests(output_tests PROPERTIES LABELS "report")

# The command-line program: main.cpp, the shared part (cli, vary, sweep_dir), one file a verb.
# The verbs are compiled once (stringimpact_cli, an object library) and linked into up to two
# programs:
#   stringimpact          what the user runs. With STRINGIMPACT_FAST_START (ON by default, not
#                         with the sanitizers) it is linked statically: it starts about 2 ms
#                         sooner than a program that loads libstdc++ and friends (most of a
#                         short run's wall time; bench/process_floor.py measures it). A static
#                         program cannot load a plugin (a plugin shares the host's C and C++
#                         runtime, and a static program has none to share), so when plugins are
#                         asked (--plugin, STRINGIMPACT_PLUGINS) it hands the command line,
#                         unchanged, to its companion:
#   stringimpact-plugins  the same program linked dynamically, beside it (the build directory,
#                         P/bin), which loads the plugins and runs the verb (app/main.cpp).
# With STRINGIMPACT_FAST_START=OFF, or a sanitizer build, stringimpact is the dynamic program
# and there is no companion. STRINGIMPACT_STATIC_CLI=ON: stringimpact is static and has no
# companion, and it refuses every plugin (exit 2).
add_library(stringimpact_cli OBJECT cli.cpp vary.cpp sweep_dir.cpp run.cpp solvers_verb.cpp
  keys_verb.cpp critical_verb.cpp sweep_verb.cpp merge.cpp validate_verb.cpp)
target_link_libraries(stringimpact_cli PUBLIC stringimpact::registry stringimpact::plugins
  stringimpact::validate stringimpact::critical stringimpact::output CLI11::CLI11)
add_executable(stringimpact main.cpp)
target_link_libraries(stringimpact PRIVATE stringimpact_cli)
set_target_properties(stringimpact PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
option(STRINGIMPACT_FAST_START
  "Link stringimpact statically and hand plugin runs to a dynamic stringimpact-plugins" ON)
option(STRINGIMPACT_STATIC_CLI "Link the stringimpact executable statically (no plugins)" OFF)
# --eh-frame-hdr: gcc omits it for -static, and the first exception thrown (CLI11 throws
# for --help, --version) then sorts every FDE in the binary: a millisecond.
set(_si_static_link -static -Wl,--eh-frame-hdr)
set(STRINGIMPACT_PLUGIN_HOST "")  # the companion's target, when there is one (tests, install)
if(STRINGIMPACT_STATIC_CLI AND NOT STRINGIMPACT_SANITIZE)
  target_link_options(stringimpact PRIVATE ${_si_static_link})
  target_compile_definitions(stringimpact PRIVATE STRINGIMPACT_STATIC_CLI=1)
  # A build directory configured before plugins keeps the old default (ON) in its cache.
  message(WARNING "STRINGIMPACT_STATIC_CLI=ON: the stringimpact program cannot load plugins "
    "(--plugin, STRINGIMPACT_PLUGINS); the tests plugins and package check its refusal. "
    "-DSTRINGIMPACT_STATIC_CLI=OFF (the default) for plugins.")
elseif(STRINGIMPACT_FAST_START AND NOT STRINGIMPACT_SANITIZE)
  target_link_options(stringimpact PRIVATE ${_si_static_link})
  target_compile_definitions(stringimpact PRIVATE STRINGIMPACT_PLUGIN_HOST="stringimpact-plugins")
  add_executable(stringimpact_plugin_host main.cpp)
  target_link_libraries(stringimpact_plugin_host PRIVATE stringimpact_cli)
  set_target_properties(stringimpact_plugin_host PROPERTIES OUTPUT_NAME stringimpact-plugins
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  # Built with stringimpact, so that `--plugin` works from every build that has the program.
  add_dependencies(stringimpact stringimpact_plugin_host)
  set(STRINGIMPACT_PLUGIN_HOST stringimpact_plugin_host)
endif()
set(STRINGIMPACT_PLUGIN_HOST ${STRINGIMPACT_PLUGIN_HOST} PARENT_SCOPE)

foreach(_si_program stringimpact ${STRINGIMPACT_PLUGIN_HOST})  # main.cpp's --version
  target_compile_definitions(${_si_program} PRIVATE STRINGIMPACT_VERSION="${PROJECT_VERSION}")
endforeach()

# The command-line contract: exit codes, stdout discipline, nothing written on error.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(cli PROPERTIES LABELS "cli")
# Issue 9: no user string is executed (gnuplot), output directories are atomic, never followed
# out through a link, never a mix of two runs. The kill -9 test takes a minute or two: "slow".
add_test(NAME cli_hostile_output COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/hostile_output_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(cli_hostile_output PROPERTIES LABELS "cli" TIMEOUT 300)
# Issue 24: --plot-format png|pdf|svg on run, sweep and validate; unknown formats refused;
# our labels enhanced, the user's literal. A few seconds.
add_test(NAME cli_plot_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/plot_format_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(cli_plot_format PROPERTIES LABELS "cli" TIMEOUT 300)
add_test(NAME cli_kill COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/kill_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(cli_kill PROPERTIES LABELS "cli;slow" TIMEOUT 900)

# critical / sweep (issue 5): the jump finder and the one-key sweep, as a library so that the
# tests can call them with any solver.
add_library(stringimpact_critical critical.cpp sweep.cpp points.cpp)
add_library(stringimpact::critical ALIAS stringimpact_critical)
target_include_directories(stringimpact_critical PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
find_package(Threads REQUIRED)
target_link_libraries(stringimpact_critical PUBLIC stringimpact::core stringimpact::output
  Threads::Threads)
target_link_libraries(stringimpact PRIVATE stringimpact::critical)

add_executable(critical_tests tests/critical_test.cpp)
target_link_libraries(critical_tests PRIVATE stringimpact::critical stringimpact::registry
  GTest::gtest_main)
gtest_discover_tests(critical_tests PROPERTIES LABELS "critical")
stringimpact_test_labels(critical_tests LABELS "critical" SLOW Solvers/CanonicalJumps.AllSixInMassUpTo56/moc)
target_compile_definitions(critical_tests PRIVATE STRINGIMPACT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Issue 9's hostile scenes and command lines: exit 0 with a right answer or 2/3 with the
# reason, refused before the work.
add_test(NAME cli_reproducers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/reproducers_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(cli_reproducers PROPERTIES LABELS "cli" TIMEOUT 300)
# Issue 26: every solver at the extremes of each scene number answers or refuses, no hang, no
# inf or nan printed (192 runs; most refuse in milliseconds, a few answer in seconds: ~25 s in
# Release). "slow": the sanitizer build's -O1 makes those few exceed the test's 30 s a run.
add_test(NAME cli_edges COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/edges_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(cli_edges PROPERTIES LABELS "cli;slow" TIMEOUT 900)
# Issue 26: six scenes of the random bounded family that uniform steps could not meet at
# --tol 1e-6: met, and within the estimates of a --tol 1e-8 solve (~75 s in Release).
add_test(NAME moc_bounded_family COMMAND /usr/bin/env python3
  ${CMAKE_CURRENT_SOURCE_DIR}/tests/bounded_family_test.py $<TARGET_FILE:stringimpact>)
set_tests_properties(moc_bounded_family PROPERTIES LABELS "cli;moc;slow" TIMEOUT 900)
# moc's first-contact estimate on four kicked scenes of the family where it had been below its
# error: now within it, against a --tol 1e-8 solve (~40 s in Release).
add_test(NAME moc_kicked_honesty COMMAND /usr/bin/env python3
  ${CMAKE_CURRENT_SOURCE_DIR}/tests/kicked_honesty_test.py $<TARGET_FILE:stringimpact>)
set_tests_properties(moc_kicked_honesty PROPERTIES LABELS "cli;moc;honesty;slow" TIMEOUT 900)
# --solver auto, the default (issue 11): which solver it takes, and that its record is that solver's.
add_test(NAME cli_auto COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/auto_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(cli_auto PROPERTIES LABELS "cli" TIMEOUT 300)
# scripts/figure-skew.sh (issue 11) on a 3-angle grid: the CSV's header, its rows against direct
# runs, the failing cells, OUTDIR's rules. About 15 s.
add_test(NAME figure_skew COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/figure_skew_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(figure_skew PROPERTIES LABELS "cli" TIMEOUT 300)
# `keys` (the scene file's keys, from core/scene.hpp's scene_schema, the docs' scene-key table):
# its formats agree, and the parser takes every key it lists.
add_test(NAME cli_keys COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/keys_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(cli_keys PROPERTIES LABELS "cli")
# The solver table (`solvers --markdown`, included by docs/accuracy.md) and `solvers --json`
# agree with the traits.
add_test(NAME solver_table COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/solver_table_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(solver_table PROPERTIES LABELS "cli")

# validate (issue 12): every solver on the conformance cases (validation/conformance/conformance.hpp), as a
# library so that validate_tests can hand it a solver that lies.
add_library(stringimpact_validate validate.cpp)
add_library(stringimpact::validate ALIAS stringimpact_validate)
target_include_directories(stringimpact_validate PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
target_link_libraries(stringimpact_validate PUBLIC stringimpact::conformance stringimpact::registry
  stringimpact::output)
add_executable(validate_tests tests/validate_test.cpp)
target_link_libraries(validate_tests PRIVATE stringimpact::validate GTest::gtest_main)
gtest_discover_tests(validate_tests PROPERTIES LABELS "validate")
# The quick run is part of the test command (about 12 s); exit 3 on a failing row fails it.
add_test(NAME validate_quick COMMAND stringimpact validate --quick)
set_tests_properties(validate_quick PROPERTIES LABELS "cli;validate" TIMEOUT 1200)
# The verb's JSON/CSV shapes, exit codes on bad input, --output's files (about 10 s).
add_test(NAME cli_validate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/validate_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(cli_validate PROPERTIES LABELS "cli;validate" TIMEOUT 300)
# scripts/figures.sh in its reduced mode (FIGURES_QUICK=1): every PNG and CSV, sane numbers.
# "slow": its solves run under a timeout (FIGURES_TIMEOUT=8), and in the sanitizer build (~10x
# slower) whole curves time out and its checks on them fail (seen in .ci/run's second pass).
add_test(NAME figures COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/figures_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(figures PROPERTIES LABELS "cli;slow" TIMEOUT 300)

# Issue 12: --grid, --jobs (the same bytes for every J), --shard and merge, resume after
# kill -9. About 15 s.
add_test(NAME sweep_scale COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(sweep_scale PROPERTIES LABELS "cli;sweep" TIMEOUT 300)
# Issue 12, for real: two shards under GNU parallel, merged (about 3 s); a 4-task job array on
# a single-node Slurm that the test starts and stops itself (root; about 15 s). Without the
# packages (scripts/setup.sh installs them) they are skipped (exit 77), never passed.
add_test(NAME sweep_gnu_parallel COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep_parallel_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(sweep_gnu_parallel PROPERTIES LABELS "cli;sweep" TIMEOUT 300
  SKIP_RETURN_CODE 77)
add_test(NAME sweep_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep_slurm_test.sh
  $<TARGET_FILE:stringimpact>)
set_tests_properties(sweep_slurm PROPERTIES LABELS "cli;sweep;slurm;slow" TIMEOUT 300
  SKIP_RETURN_CODE 77)
add_executable(points_tests tests/points_test.cpp)
target_link_libraries(points_tests PRIVATE stringimpact::critical GTest::gtest_main)
gtest_discover_tests(points_tests PROPERTIES LABELS "sweep")

# Plugins (issue 25): every bad plugin refused with exit 2 and its reason, nothing registered;
# h0-euler (examples/out-of-tree-solver) loaded, run, validated and compared with analytic; a
# plugin's solver never taken by --solver auto. About 10 s. The test plugins: tests/plugins.
add_subdirectory(tests/plugins)
if(STRINGIMPACT_STATIC_CLI AND NOT STRINGIMPACT_SANITIZE)
  set(_si_cli_kind static)
elseif(STRINGIMPACT_PLUGIN_HOST)
  set(_si_cli_kind front)  # the dynamic checks, through the static front and its companion
else()
  set(_si_cli_kind dynamic)
endif()
add_test(NAME plugins COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/plugins_test.sh
  $<TARGET_FILE:stringimpact> ${CMAKE_CURRENT_BINARY_DIR}/tests/plugins ${_si_cli_kind})
set_tests_properties(plugins PROPERTIES LABELS "cli;plugins" TIMEOUT 300)
# The loader in-process: every traits rule, all-or-none, a failed load changes nothing.
add_executable(plugin_loader_tests tests/plugin_loader_test.cpp)
target_link_libraries(plugin_loader_tests PRIVATE stringimpact::plugins GTest::gtest_main)
target_compile_definitions(plugin_loader_tests PRIVATE
  TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/tests/plugins")
add_dependencies(plugin_loader_tests test_plugins)
gtest_discover_tests(plugin_loader_tests PROPERTIES LABELS "plugins")
