# The convolution-integral solver (seed 000 eqs. 4/8 as a second-kind Volterra system).
add_library(stringimpact_convolution
  integral.cpp
  mass_ends.cpp
)
add_library(stringimpact::convolution ALIAS stringimpact_convolution)
target_include_directories(stringimpact_convolution PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
# validation: the h = 0 reduction (h0_integrate) is shared with the `analytic` solver.
target_link_libraries(stringimpact_convolution PUBLIC stringimpact::core stringimpact::validation
  Boost::boost stringimpact::fftw3)

# Exact references, order, fast path, field.
add_executable(integral_tests tests/integral_test.cpp)
# moc: the reference of a mass on a string with ends and a support (IntegralMassEnds.*).
target_link_libraries(integral_tests PRIVATE stringimpact::convolution
  stringimpact::characteristics GTest::gtest_main)
gtest_discover_tests(integral_tests PROPERTIES LABELS "integral")
