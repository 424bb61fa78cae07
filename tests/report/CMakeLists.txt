# The report (report/): statistics, tables and verdicts on synthetic databases built in the test, and the
# `runout report|check` commands as a user meets them (exit codes, formats, figures).
add_executable(test_report_units test_report_units.cpp)
target_link_libraries(test_report_units PRIVATE runout_report GTest::gtest GTest::gtest_main)
target_compile_definitions(test_report_units PRIVATE RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_report_units PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

add_executable(test_report_cli test_report_cli.cpp)
target_link_libraries(test_report_cli PRIVATE runout_report GTest::gtest GTest::gtest_main)
target_compile_definitions(test_report_cli PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>"
                                                   RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_report_cli runout)
gtest_discover_tests(test_report_cli PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# Monte Carlo operating characteristics of the version 3 claim rules (seeded, a few seconds).
add_executable(test_report_operating_characteristics test_operating_characteristics.cpp)
target_link_libraries(test_report_operating_characteristics PRIVATE runout_report GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_report_operating_characteristics PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# A study that varies `model`: side-by-side verdicts, per-model tables, --model, and one-model output as before.
add_executable(test_report_models test_report_models.cpp)
target_link_libraries(test_report_models PRIVATE runout_report GTest::gtest GTest::gtest_main)
target_compile_definitions(test_report_models PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>"
                                                      RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_report_models runout)
gtest_discover_tests(test_report_models PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# report/gap.py (issue 16, point 5): the decomposition table on synthetic studies, against hand-computed values.
add_executable(test_report_gap test_report_gap.cpp)
target_link_libraries(test_report_gap PRIVATE runout_report GTest::gtest GTest::gtest_main)
target_compile_definitions(test_report_gap PRIVATE RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_report_gap PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)
