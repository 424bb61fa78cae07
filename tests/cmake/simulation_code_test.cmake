# What the simulation-code fingerprint (cmake/git_version.cmake) covers: it changes with a source file of
# the simulation, a new such file, or the compiler and flags; it does not change with a README, a test or the
# report. Run as `cmake -DSCRIPT=cmake/git_version.cmake -DWORK=<scratch dir> -P simulation_code_test.cmake`.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/src/lbmcore/src ${WORK}/src/lbmcore/tests ${WORK}/src/collapse ${WORK}/src/apps ${WORK}/src/docs
     ${WORK}/src/tests ${WORK}/src/report)
file(WRITE ${WORK}/src/lbmcore/src/solver.cpp "int collide() { return 1; }\n")
file(WRITE ${WORK}/src/lbmcore/README.md "the library\n")
file(WRITE ${WORK}/src/lbmcore/tests/test_solver.cpp "void test_collide() {}\n")
file(WRITE ${WORK}/src/collapse/run.hpp "#pragma once\n")
file(WRITE ${WORK}/src/apps/runout.cpp "int main() {}\n")
file(WRITE ${WORK}/src/apps/cmd_report.cpp "void report() {}\n")
file(WRITE ${WORK}/src/CMakeLists.txt "project(x)\n")
file(WRITE ${WORK}/src/docs/NOTES.md "notes\n")
file(WRITE ${WORK}/src/tests/test_a.cpp "void t() {}\n")
file(WRITE ${WORK}/src/report/tables.cpp "void tables() {}\n")

function(fingerprint build_id out)
  execute_process(COMMAND ${CMAKE_COMMAND} -DSRC=${WORK}/src -DOUT=${WORK}/header.hpp "-DBUILD_ID=${build_id}"
                          -P ${SCRIPT} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "git_version.cmake failed: ${rc}")
  endif()
  file(READ ${WORK}/header.hpp header)
  if(NOT header MATCHES "#define RUNOUT_SIMULATION_CODE \"([0-9a-f]+)\"")
    message(FATAL_ERROR "no RUNOUT_SIMULATION_CODE in:\n${header}")
  endif()
  string(LENGTH "${CMAKE_MATCH_1}" n)
  if(NOT n EQUAL 16)
    message(FATAL_ERROR "fingerprint ${CMAKE_MATCH_1} is not 16 hex digits")
  endif()
  set(${out} ${CMAKE_MATCH_1} PARENT_SCOPE)
endfunction()

function(expect what a b same)
  if(same AND NOT a STREQUAL b)
    message(FATAL_ERROR "${what}: the fingerprint changed (${a} -> ${b}); it should not")
  elseif(NOT same AND a STREQUAL b)
    message(FATAL_ERROR "${what}: the fingerprint stayed ${a}; it should change")
  endif()
  message(STATUS "${what}: ${a} -> ${b} (as expected)")
endfunction()

fingerprint("gcc 12 -O3" base)
fingerprint("gcc 12 -O3" again)
expect("the same tree twice" ${base} ${again} TRUE)

file(APPEND ${WORK}/src/lbmcore/README.md "more words\n")
file(APPEND ${WORK}/src/docs/NOTES.md "more notes\n")
file(APPEND ${WORK}/src/tests/test_a.cpp "void u() {}\n")
file(APPEND ${WORK}/src/report/tables.cpp "void more() {}\n")
file(APPEND ${WORK}/src/apps/cmd_report.cpp "void more() {}\n")
file(APPEND ${WORK}/src/lbmcore/tests/test_solver.cpp "void test_more() {}\n")
fingerprint("gcc 12 -O3" docs)
expect("docs, tests (lbmcore's own too), report and another command edited" ${base} ${docs} TRUE)

fingerprint("gcc 12 -O2" flags)
expect("other compiler flags" ${docs} ${flags} FALSE)

file(APPEND ${WORK}/src/lbmcore/src/solver.cpp "// a comment\n")
fingerprint("gcc 12 -O3" source)
expect("a simulation source edited" ${docs} ${source} FALSE)

file(WRITE ${WORK}/src/collapse/extra.cpp "void extra() {}\n")
fingerprint("gcc 12 -O3" added)
expect("a simulation source added" ${source} ${added} FALSE)

file(APPEND ${WORK}/src/apps/runout.cpp "// simulate\n")
fingerprint("gcc 12 -O3" entry)
expect("the simulate entry point edited" ${added} ${entry} FALSE)

file(REMOVE_RECURSE ${WORK})
