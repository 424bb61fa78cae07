# The results database: an RAII layer over sqlite3, the schema migrator and the store the runner, status/show
# and the report use. Knows nothing of LAMMPS or the simulation (campaigns and report sit above it).
find_package(SQLite3 REQUIRED)
add_library(runout_db STATIC sqlite.cpp migrate.cpp run_files.cpp blob_codec.cpp fluid_grid.cpp grain_set.cpp store.cpp
                             exchange.cpp)
target_include_directories(runout_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(runout_db PUBLIC SQLite::SQLite3 nlohmann_json::nlohmann_json)
