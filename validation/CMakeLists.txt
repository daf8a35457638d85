add_library(stringimpact_validation
  exact/analytic.cpp
  exact/h0.cpp
  exact/moving_load.cpp
  exact/moving_mass_ends.cpp
)
add_library(stringimpact::validation ALIAS stringimpact_validation)
target_include_directories(stringimpact_validation PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
target_link_libraries(stringimpact_validation PUBLIC stringimpact::core Boost::boost)

add_executable(validation_tests exact/tests/analytic_test.cpp)
target_link_libraries(validation_tests PRIVATE stringimpact::validation GTest::gtest_main)
gtest_discover_tests(validation_tests)

# The moving point force's exact field (issue 28).
add_executable(moving_load_tests exact/tests/moving_load_test.cpp)
target_link_libraries(moving_load_tests PRIVATE stringimpact::validation GTest::gtest_main)
gtest_discover_tests(moving_load_tests)
# The guided mass on a string with ends at h = 0 (reduction 5d's history).
add_executable(moving_mass_ends_tests exact/tests/moving_mass_ends_test.cpp)
target_link_libraries(moving_mass_ends_tests PRIVATE stringimpact::validation GTest::gtest_main)
gtest_discover_tests(moving_mass_ends_tests)
# The analytic solver's moving loads (reduction 5) through the driver.
add_executable(analytic_moving_tests exact/tests/analytic_moving_test.cpp)
target_link_libraries(analytic_moving_tests PRIVATE stringimpact::validation GTest::gtest_main)
gtest_discover_tests(analytic_moving_tests)

# Every registered solver against every other on a β × angle grid (app/registry, so new
# solvers join automatically).
add_executable(cross_check_tests conformance/tests/cross_check_test.cpp)
target_link_libraries(cross_check_tests PRIVATE stringimpact::registry GTest::gtest_main)
gtest_discover_tests(cross_check_tests PROPERTIES LABELS "integral;cross-check")
stringimpact_test_labels(cross_check_tests LABELS "integral;cross-check")

# Strings with fixed ends: moc's every contact against the exact method of steps.
add_executable(bounded_cross_check_tests conformance/tests/bounded_cross_check_test.cpp)
target_link_libraries(bounded_cross_check_tests PRIVATE stringimpact::registry GTest::gtest_main)
gtest_discover_tests(bounded_cross_check_tests PROPERTIES LABELS "cross-check;bounded")
stringimpact_test_labels(bounded_cross_check_tests LABELS "cross-check;bounded" SLOW
  BoundedGeneral.MocAndSpectralAgree
  BoundedGeneral.SpectralStartsFinerWhereItsFirstLevelPassesTheWaveSpeed
  BoundedGeneral.ALightPointRestsUntilTheReflectionPushesIt
  Betas/BoundedContacts.MocFollowsEveryContactOfTheMethodOfSteps/10
  Betas/BoundedContacts.MocFollowsEveryContactOfTheMethodOfSteps/11)

# Issue 9's hostile scenes through the registry (the CLI's path): refused before working,
# unsupported with the limit named, or right (the same numbers in other units and places).
add_executable(hostile_tests conformance/tests/hostile_test.cpp)
target_link_libraries(hostile_tests PRIVATE stringimpact::registry GTest::gtest_main)
gtest_discover_tests(hostile_tests PROPERTIES LABELS "hostile")

# The conformance cases, as a library so that the `validate` verb runs the same cases. It takes
# the solvers it checks as an argument: core and the exact solutions only, not the registry.
# conformance_tests passes the registry's solvers: every registered solver × every case (label
# "conformance"; the cross-check is one test for all solvers, each (solver, scene) solved once).
add_library(stringimpact_conformance conformance/conformance.cpp)
add_library(stringimpact::conformance ALIAS stringimpact_conformance)
target_include_directories(stringimpact_conformance PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
target_link_libraries(stringimpact_conformance PUBLIC stringimpact::core
  PRIVATE stringimpact::validation)

add_executable(conformance_tests conformance/tests/conformance_test.cpp)
target_link_libraries(conformance_tests PRIVATE stringimpact::conformance stringimpact::registry
  GTest::gtest_main)
gtest_discover_tests(conformance_tests PROPERTIES LABELS "conformance" TIMEOUT 900)
stringimpact_test_labels(conformance_tests LABELS "conformance")

# The honesty rule (issue 11) on every exact reference case (central impact at beta = 0.01, 1,
# 100; h = 0 skew; the bounded canonical case) at every --tol 1e-4 ... 1e-10 for moc and
# integral, the two fastest; spectral and fd at 1e-4, 1e-5 (their tight tolerances take
# 15-50 s a solve: measured by hand with the same script, all within their estimates). Every
# answer's measured error <= its estimate, or the test fails; and the median estimate / error of
# moc and integral is at most 10 (tightness, issue 26). About 1 min; "slow": not in the
# sanitizer pass.
add_test(NAME honesty COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/conformance/tests/honesty_test.py
  $<TARGET_FILE:stringimpact> moc:1e-4..1e-10 integral:1e-4..1e-10 spectral:1e-4..1e-5
  fd:1e-4..1e-5)
set_tests_properties(honesty PROPERTIES LABELS "validation;slow" TIMEOUT 900)
