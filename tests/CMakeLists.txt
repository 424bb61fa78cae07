# Tests mirror the source tree. Labels: quick (unit, seconds), validation (physics against analytic or
# published values, minutes), long (whole collapses). `ctest -L quick` is the fast tier.
include(GoogleTest)
# tests/support/ (shared test helpers) is included as "tests/support/...".
include_directories(${PROJECT_SOURCE_DIR})

# The parameter-table engine (common/): kinds, limits, choices, unknown keys, derived and element rows.
add_executable(test_common_units common/test_param_table.cpp)
target_link_libraries(test_common_units PRIVATE runout_common GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_common_units PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# Plain C++ units of the collapse library: no LAMMPS instance.
add_executable(test_collapse_units
  collapse/test_measure.cpp collapse/test_case_spec.cpp collapse/test_contact_law.cpp
  collapse/test_grain_sizes.cpp collapse/test_deposition.cpp collapse/test_case_identity.cpp
  collapse/test_collapse_state.cpp collapse/test_fluid_plan.cpp collapse/test_metric_catalogue.cpp
  collapse/test_estimate.cpp collapse/test_model_choices.cpp collapse/test_column_file.cpp
  collapse/test_crosscheck.cpp)
target_link_libraries(test_collapse_units PRIVATE runout_collapse GTest::gtest GTest::gtest_main)
target_compile_definitions(test_collapse_units PRIVATE RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_collapse_units PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# LAMMPS-backed physics tests (a main that owns MPI).
add_executable(test_dem_physics lammps/test_main.cpp lammps/test_contacts.cpp lammps/test_column_rest.cpp)
target_link_libraries(test_dem_physics PRIVATE runout_collapse GTest::gtest)
gtest_discover_tests(test_dem_physics PROPERTIES LABELS validation DISCOVERY_TIMEOUT 60)

# The prepared column shared through a cache directory (runout simulate --column-dir): hit, miss and off
# give bit-identical metrics; concurrent runs racing for a key. Runs the CLI as child processes.
add_executable(test_column_cache lammps/test_column_cache.cpp)
target_link_libraries(test_column_cache PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_column_cache PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_column_cache runout)
gtest_discover_tests(test_column_cache PROPERTIES LABELS long DISCOVERY_TIMEOUT 60)

# Checkpoints of the collapse and `simulate --resume` (also through `runout run`): a run killed after a
# checkpoint and resumed gives the uninterrupted run's outputs byte for byte, dry and submerged; checkpoints of
# another case or code are refused. Runs the CLI as child processes (whole small collapses: label long).
add_executable(test_checkpoint_resume collapse/test_checkpoint_resume.cpp)
target_link_libraries(test_checkpoint_resume PRIVATE runout_campaigns GTest::gtest GTest::gtest_main
                                                     nlohmann_json::nlohmann_json)
target_compile_definitions(test_checkpoint_resume PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_checkpoint_resume runout)
gtest_discover_tests(test_checkpoint_resume PROPERTIES LABELS long DISCOVERY_TIMEOUT 60 TIMEOUT 600)

# fix lbm/psm: keyword parsing and rendering (quick, no LAMMPS), settling disc, momentum balance
# (validation; LAMMPS + lbmcore).
add_executable(test_coupling_units coupling/test_lbm_psm_params.cpp)
target_link_libraries(test_coupling_units PRIVATE runout_fix_params GTest::gtest GTest::gtest_main)
target_compile_definitions(test_coupling_units PRIVATE RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_coupling_units PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)
add_executable(test_coupling lammps/test_main.cpp coupling/test_settling.cpp coupling/test_momentum.cpp
  coupling/test_hydrostatics.cpp coupling/test_stability.cpp coupling/test_ibb_wall_gap.cpp)
target_link_libraries(test_coupling PRIVATE runout_collapse GTest::gtest)
gtest_discover_tests(test_coupling PROPERTIES LABELS validation DISCOVERY_TIMEOUT 60)
# fix lbm/psm decomposed over MPI ranks against one rank (issue 17): under mpirun at 2 and 4 ranks (4
# oversubscribed on a 2-core machine).
add_executable(test_coupling_mpi lammps/test_main.cpp coupling/test_decomposed.cpp)
target_link_libraries(test_coupling_mpi PRIVATE runout_collapse GTest::gtest)
foreach(ranks 2 4)
  add_test(NAME CouplingMpi.${ranks}Ranks
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
                   $<TARGET_FILE:test_coupling_mpi>)
  set_tests_properties(CouplingMpi.${ranks}Ranks PROPERTIES LABELS validation ENVIRONMENT
                       "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1" TIMEOUT 300)
  # The hydrostatic column of test_coupling (issue 17, point 2), decomposed at 2 and 4 ranks.
  add_test(NAME CouplingMpi.Hydrostatics.${ranks}Ranks
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
                   $<TARGET_FILE:test_coupling> --gtest_filter=SubmergedColumn.*)
  set_tests_properties(CouplingMpi.Hydrostatics.${ranks}Ranks PROPERTIES LABELS validation ENVIRONMENT
                       "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1" TIMEOUT 600)
endforeach()
# The small submerged collapse against its dry twin over three seeds (whole collapses: label long).
add_executable(test_coupling_long lammps/test_main.cpp coupling/test_wet_dry.cpp)
target_link_libraries(test_coupling_long PRIVATE runout_collapse GTest::gtest)
gtest_discover_tests(test_coupling_long PROPERTIES LABELS long DISCOVERY_TIMEOUT 60)

# The CLI as a user meets it: exit codes, messages, outputs.
add_executable(test_cli cli/test_cli.cpp)
target_link_libraries(test_cli PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_cli runout)
gtest_discover_tests(test_cli TEST_FILTER "*BadInput*:Cli*" PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_cli TEST_FILTER "SmallCollapse*" TEST_SUFFIX "" PROPERTIES LABELS long DISCOVERY_TIMEOUT 60)

# Hostile input files and options (issue 19): numbers beyond a double, deep nesting, huge values, a directory
# as the case file, non-finite option values. Exit 2 with a readable message, never a crash.
add_executable(test_cli_input_limits cli/test_cli_input_limits.cpp)
target_link_libraries(test_cli_input_limits PRIVATE GTest::gtest GTest::gtest_main)
target_compile_definitions(test_cli_input_limits PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_cli_input_limits runout)
gtest_discover_tests(test_cli_input_limits PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# What simulate leaves in --out (issue 19): another run's directory refused unless --force, --dump frames at
# stated times, the fluid fields' .pvd series. Tiny cases, a few seconds each.
add_executable(test_cli_run_outputs cli/test_cli_run_outputs.cpp)
target_link_libraries(test_cli_run_outputs PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_run_outputs PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_cli_run_outputs runout)
gtest_discover_tests(test_cli_run_outputs PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# Fluid scenes from JSON: validation scenes and bad-scene refusals (runout fluid).
add_subdirectory(validation)

# The results database (db/): leases, ingest, crashes, concurrent runners.
add_subdirectory(db)

# The report (report/): tables, claims and figures from a results database.
add_subdirectory(report)

# Studies, the campaign runner and its reliability (tests/campaigns/).
add_subdirectory(campaigns)

# What the simulation-code fingerprint (cmake/git_version.cmake) covers: checkpoints, prepared columns and
# staleness are keyed by it, so docs-only commits keep them and a source edit does not.
add_test(NAME SimulationCode.FingerprintCoversTheSimulationSourcesAndBuildOnly
         COMMAND ${CMAKE_COMMAND} -DSCRIPT=${PROJECT_SOURCE_DIR}/cmake/git_version.cmake
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/simulation_code_scratch
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/simulation_code_test.cmake)
set_tests_properties(SimulationCode.FingerprintCoversTheSimulationSourcesAndBuildOnly PROPERTIES LABELS quick)

# The layer rule (README, Layout): the campaigns, the database and the report never link LAMMPS. Their link
# closures are written at configure time; the test reads them (and fails naming the target that links it).
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/link_closure.cmake)
set(layer_closures "")
foreach(target IN ITEMS runout_campaigns runout_db runout_report)
  runout_link_closure(${target} closure)
  list(JOIN closure "\n" closure_lines)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/layers/${target}.txt "${closure_lines}\n")
  list(APPEND layer_closures ${CMAKE_CURRENT_BINARY_DIR}/layers/${target}.txt)
endforeach()
add_test(NAME Layers.NoLammpsBelowTheCampaigns
         COMMAND ${CMAKE_COMMAND} "-DCLOSURES=${layer_closures}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/no_lammps_test.cmake)
set_tests_properties(Layers.NoLammpsBelowTheCampaigns PROPERTIES LABELS quick)

# What a first real user hit (issue 19, rows 1 and 4 and the extras): non-ASCII paths, size limits, the
# plan's estimate, defaults in --help.
add_executable(test_cli_hardening cli/test_cli_hardening.cpp)
target_link_libraries(test_cli_hardening PRIVATE GTest::gtest GTest::gtest_main)
target_compile_definitions(test_cli_hardening PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_cli_hardening runout)
gtest_discover_tests(test_cli_hardening PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# The executor flags and `runout collect` at the command line, without a Slurm (issue 17).
add_executable(test_cli_executor cli/test_cli_executor.cpp)
target_link_libraries(test_cli_executor PRIVATE GTest::gtest GTest::gtest_main)
target_compile_definitions(test_cli_executor PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_cli_executor runout)
gtest_discover_tests(test_cli_executor PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# Whole studies through a real, private, single-node Slurm started by the test (issue 17; tests/slurm/): the
# smoke study against the local executor, a task cancelled and resumed. Skipped (77) only when the Slurm or
# munge binaries are absent. PROCESSORS 2: its tasks use both cores of the CI machine.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME Slurm.StudiesThroughAPrivateSlurm
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm_study.py $<TARGET_FILE:runout>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(Slurm.StudiesThroughAPrivateSlurm
                     PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 400 PROCESSORS 2)
