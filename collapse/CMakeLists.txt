# The simulation of one collapse case: case model, deposition, LAMMPS driver, measurements.
# measure/deposition/case code is plain C++; collapse_run and lammps_session drive LAMMPS via lammps-fix.
add_library(runout_collapse STATIC
  case_spec.cpp contact_law.cpp grain_sizes.cpp deposition.cpp measure.cpp dem_setup.cpp
  lammps_session.cpp collapse_run.cpp case_identity.cpp submerged.cpp collapse_state.cpp checkpoint.cpp)
target_include_directories(runout_collapse PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(runout_collapse PUBLIC runout_lammps_fix nlohmann_json::nlohmann_json MPI::MPI_CXX)
