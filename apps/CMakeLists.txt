add_executable(runout runout.cpp case_input.cpp cmd_simulate.cpp cmd_case.cpp cmd_bench.cpp cmd_bench_lbm.cpp cmd_fluid.cpp cmd_permeability.cpp cmd_campaign.cpp cmd_db.cpp cmd_exchange.cpp cmd_report.cpp cmd_crosscheck.cpp)
target_include_directories(runout PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(runout PRIVATE runout_collapse runout_campaigns runout_fluidscene runout_report runout_db runout::lbmcore CLI11::CLI11)
add_dependencies(runout runout_git_version)
# `runout report` runs report/figures.py and reads report/claims.json from the source tree.
set_source_files_properties(cmd_report.cpp PROPERTIES COMPILE_DEFINITIONS RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(runout PRIVATE RUNOUT_VERSION="${PROJECT_VERSION}"
                                          RUNOUT_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_RELEASE}")
# The executable sits at build/runout (the README's commands use that path).
set_target_properties(runout PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
