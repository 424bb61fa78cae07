# Studies (JSON + schema), their expansion into runs, and the runner that executes runs as child processes
# and records them in the results database. No LAMMPS: cases are planned, hashed and checked for a
# resumable checkpoint with runout_case; runs are `runout simulate` child processes.
add_library(runout_campaigns STATIC study.cpp child_process.cpp runner.cpp run_cost.cpp failure_diagnosis.cpp
            slurm.cpp)
target_include_directories(runout_campaigns PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(runout_campaigns PRIVATE RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(runout_campaigns PUBLIC runout_case runout_db nlohmann_json::nlohmann_json)
