add_executable(bench_moc bench_moc.cpp)
target_link_libraries(bench_moc PRIVATE stringimpact::registry)

add_executable(bench_integral bench_integral.cpp)
target_link_libraries(bench_integral PRIVATE stringimpact::registry)

add_executable(bench_spectral bench_spectral.cpp)
target_link_libraries(bench_spectral PRIVATE stringimpact::registry)

add_executable(bench_bounded bench_bounded.cpp)
target_link_libraries(bench_bounded PRIVATE stringimpact::registry stringimpact::critical)

# Every registered solver (read from the registry), work–precision and equal-error times.
add_executable(bench_solvers bench_solvers.cpp)
target_link_libraries(bench_solvers PRIVATE stringimpact::registry)

# moc's raw levels on a chosen step map (uniform, graded, refined): README's checks where no
# other solver answers.
add_executable(moc_levels moc_levels.cpp)
target_link_libraries(moc_levels PRIVATE stringimpact::characteristics)

# scripts/results.sh --quick into the build tree, then its pages checked (header, tables whose
# numbers parse, pictures): the command that regenerates the docs' measured pages (issue 24).
add_test(NAME results_quick
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/results/test_quick.sh ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/results_quick)
set_tests_properties(results_quick PROPERTIES LABELS "slow" TIMEOUT 900)
