include(GoogleTest)

# quick: unit tests, seconds in total. validation: physics against analytic or published values
# (each test < ~60 s on one core at -O2/-O3).
function(lbmcore_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE runout::lbmcore GTest::gtest_main)
  gtest_discover_tests(${name} TEST_PREFIX "lbmcore." PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

lbmcore_test(lbmcore_unit_tests quick
  test_collision.cpp
  test_disc_coverage.cpp
  test_units.cpp
  test_solver_basics.cpp
  test_io.cpp
  test_benchmark.cpp
  test_precision.cpp
  test_streaming.cpp
  test_decomposition.cpp
  test_ibb_basics.cpp)
lbmcore_test(lbmcore_validation_tests validation
  test_channel_flows.cpp
  test_taylor_green.cpp
  test_conservation.cpp
  test_psm.cpp
  test_ibb.cpp
  test_schaefer_turek.cpp
  test_stability.cpp
  test_precision_validation.cpp)

# The .vti output read back by VTK itself (Debian's python3-vtk9). Skipped, with a note, where it is missing.
add_executable(lbmcore_write_vti_sample write_vti_sample.cpp)
target_link_libraries(lbmcore_write_vti_sample PRIVATE runout::lbmcore)
find_program(LBMCORE_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(_lbmcore_vtk_ok FALSE)
if(LBMCORE_SYSTEM_PYTHON)
  execute_process(COMMAND ${LBMCORE_SYSTEM_PYTHON} -c "import vtk" RESULT_VARIABLE _lbmcore_vtk_rc OUTPUT_QUIET
                  ERROR_QUIET)
  if(_lbmcore_vtk_rc EQUAL 0)
    set(_lbmcore_vtk_ok TRUE)
  endif()
endif()
if(_lbmcore_vtk_ok)
  add_test(NAME lbmcore_vti_write COMMAND lbmcore_write_vti_sample ${CMAKE_CURRENT_BINARY_DIR}/sample.vti
                                          ${CMAKE_CURRENT_BINARY_DIR}/sample_probes.txt)
  add_test(NAME lbmcore_vti_read_with_vtk
           COMMAND ${LBMCORE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_vti_with_vtk.py
                   ${CMAKE_CURRENT_BINARY_DIR}/sample.vti ${CMAKE_CURRENT_BINARY_DIR}/sample_probes.txt)
  set_tests_properties(lbmcore_vti_write PROPERTIES FIXTURES_SETUP lbmcore_vti LABELS quick)
  set_tests_properties(lbmcore_vti_read_with_vtk PROPERTIES FIXTURES_REQUIRED lbmcore_vti LABELS quick)
else()
  message(STATUS "lbmcore: python3 with the vtk module not found (Debian: python3-vtk9); VTK reader test skipped")
endif()
