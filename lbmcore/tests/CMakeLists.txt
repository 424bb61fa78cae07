include(GoogleTest)

# quick: unit tests, seconds in total. validation: physics against analytic or published values
# (each test < ~60 s on one core at -O2/-O3).
function(lbmcore_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE runout::lbmcore GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

lbmcore_test(lbmcore_unit_tests quick
  test_collision.cpp
  test_disc_coverage.cpp
  test_units.cpp
  test_solver_basics.cpp
  test_io.cpp)
lbmcore_test(lbmcore_validation_tests validation
  test_channel_flows.cpp
  test_taylor_green.cpp
  test_conservation.cpp
  test_psm.cpp
  test_schaefer_turek.cpp
  test_stability.cpp)
