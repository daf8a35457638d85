add_library(stringimpact_characteristics
  moc.cpp
  grid.cpp
  supersonic.cpp
)
add_library(stringimpact::characteristics ALIAS stringimpact_characteristics)
target_include_directories(stringimpact_characteristics PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
target_link_libraries(stringimpact_characteristics PUBLIC stringimpact::core)

add_executable(characteristics_tests tests/moc_test.cpp)
target_link_libraries(characteristics_tests PRIVATE stringimpact::characteristics
  stringimpact::validation GTest::gtest_main)
gtest_discover_tests(characteristics_tests PROPERTIES LABELS "moc")
stringimpact_test_labels(characteristics_tests LABELS "moc" SLOW
  MocSnapshots.AfterSeparationTheStringCarriesTheEnergyThePointLost)

add_executable(characteristics_graded_tests tests/moc_graded_test.cpp)
target_link_libraries(characteristics_graded_tests PRIVATE stringimpact::characteristics
  stringimpact::validation stringimpact::convolution GTest::gtest_main)
gtest_discover_tests(characteristics_graded_tests PROPERTIES LABELS "moc")

add_executable(characteristics_bounded_tests tests/moc_bounded_test.cpp)
target_link_libraries(characteristics_bounded_tests PRIVATE stringimpact::characteristics
  stringimpact::validation GTest::gtest_main)
gtest_discover_tests(characteristics_bounded_tests PROPERTIES LABELS "moc")
stringimpact_test_labels(characteristics_bounded_tests LABELS "moc" SLOW
  MocBoundedLimits.ANearEndThrowsThePointBackAndRestingIsNotAnEnd
  MocBoundedLimits.ASlideTowardsAnEndTurnsInAGapResolvedOnRefinedSteps
  MocBoundedKicks.AKickedSlidingPointConvergesAtSecondOrderOnRefinedSteps)

add_executable(characteristics_compliant_tests tests/moc_compliant_test.cpp)
target_link_libraries(characteristics_compliant_tests PRIVATE stringimpact::characteristics
  GTest::gtest_main)
gtest_discover_tests(characteristics_compliant_tests PROPERTIES LABELS "moc")

add_executable(characteristics_moving_tests tests/moc_moving_test.cpp)
target_link_libraries(characteristics_moving_tests PRIVATE stringimpact::characteristics
  stringimpact::validation GTest::gtest_main)
gtest_discover_tests(characteristics_moving_tests PROPERTIES LABELS "moc")

add_executable(characteristics_supersonic_tests tests/moc_supersonic_test.cpp)
target_link_libraries(characteristics_supersonic_tests PRIVATE stringimpact::characteristics
  stringimpact::validation GTest::gtest_main)
gtest_discover_tests(characteristics_supersonic_tests PROPERTIES LABELS "moc")

add_executable(characteristics_moving_bounded_tests tests/moc_moving_bounded_test.cpp)
target_link_libraries(characteristics_moving_bounded_tests PRIVATE stringimpact::characteristics
  stringimpact::validation GTest::gtest_main)
gtest_discover_tests(characteristics_moving_bounded_tests PROPERTIES LABELS "moc")
