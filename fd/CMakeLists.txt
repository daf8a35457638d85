add_library(stringimpact_fd
  fd.cpp
)
add_library(stringimpact::fd ALIAS stringimpact_fd)
target_include_directories(stringimpact_fd PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
target_link_libraries(stringimpact_fd PUBLIC stringimpact::core)

# Its own tests: the measured order (h = 0 closed form, central impact against analytic),
# the honesty of its estimate on the references, balance, snapshots, refusals.
add_executable(fd_tests tests/fd_test.cpp)
target_link_libraries(fd_tests PRIVATE stringimpact::fd stringimpact::validation
  GTest::gtest_main)
gtest_discover_tests(fd_tests PROPERTIES LABELS "fd")

# The compliant head: its order against closed forms and the head's ODE, the energy balance,
# a bounded string against its delay ODE, the stability limit (fd.hpp, STABILITY).
add_executable(fd_compliant_tests tests/fd_compliant_test.cpp)
target_link_libraries(fd_compliant_tests PRIVATE stringimpact::fd stringimpact::validation
  GTest::gtest_main)
gtest_discover_tests(fd_compliant_tests PROPERTIES LABELS "fd")

# Moving loads: the guided massless force and mass against the exact references (fd.hpp,
# MOVING LOADS).
add_executable(fd_moving_tests tests/fd_moving_test.cpp)
target_link_libraries(fd_moving_tests PRIVATE stringimpact::fd stringimpact::validation
  GTest::gtest_main)
gtest_discover_tests(fd_moving_tests PROPERTIES LABELS "fd")
