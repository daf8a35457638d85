add_library(stringimpact_spectral
  spectral.cpp
  bounded.cpp
  fourier.cpp
  solve.cpp
  moving.cpp
)
add_library(stringimpact::spectral ALIAS stringimpact_spectral)
target_include_directories(stringimpact_spectral PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/stringimpact>)
target_link_libraries(stringimpact_spectral PUBLIC stringimpact::core stringimpact::fftw3)

add_executable(spectral_tests tests/spectral_test.cpp tests/bounded_test.cpp
  tests/compliant_test.cpp tests/moving_test.cpp tests/moving_ends_test.cpp)
target_link_libraries(spectral_tests PRIVATE stringimpact::spectral stringimpact::characteristics
  stringimpact::validation GTest::gtest_main)
gtest_discover_tests(spectral_tests PROPERTIES LABELS "spectral")
stringimpact_test_labels(spectral_tests LABELS "spectral" SLOW SpectralCentral.MatchesLaplaceOracle
  SpectralBounded.SemiInfinite SpectralSnapshots.AgreeWithMoc
  SpectralLimits.NeverEndingContactStopsAtTheWorkLimit SpectralCompliant.DefaultSceneMatchesIntegral
  SpectralMoving.UnweightedMassIsCentralImpactAtBetaGamma SpectralMoving.WeightedMassMatchesAnalytic
  SpectralMoving.HeldOscillatorMatchesIntegral SpectralMovingEnds.MasslessForceMatchesImages)
