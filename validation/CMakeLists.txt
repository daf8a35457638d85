add_library(stringimpact_validation
  analytic.cpp
  integral.cpp
)
add_library(stringimpact::validation ALIAS stringimpact_validation)
target_include_directories(stringimpact_validation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stringimpact_validation PUBLIC stringimpact::core Boost::boost stringimpact::fftw3)

add_executable(validation_tests tests/analytic_test.cpp)
target_link_libraries(validation_tests PRIVATE stringimpact::validation GTest::gtest_main)
gtest_discover_tests(validation_tests)
