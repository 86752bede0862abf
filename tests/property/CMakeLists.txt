# Property tests of the update laws (label `property`), RapidCheck over generated systems.
# CTest pins RapidCheck's seed (RC_PARAMS) so that CI is reproducible; run the binary directly
# (or with another RC_PARAMS="seed=... max_success=...") to explore further.
include(GoogleTest)
add_executable(property_tests test_update_properties.cpp)
target_link_libraries(property_tests PRIVATE mppi_jump::test_support mppi_jump::engine rapidcheck rapidcheck_gtest
                      GTest::gtest_main)
target_compile_options(property_tests PRIVATE -Wall -Wextra)
gtest_discover_tests(property_tests PROPERTIES LABELS property
                     ENVIRONMENT "RC_PARAMS=seed=20240607 max_success=500 verbose_progress=0")
