# The LAMMPS adapter layer: our fix styles and their registration; fix lbm/psm is a thin layer over
# lbmcore. Only targets that include LAMMPS headers see the fmt shim.
#
# fix lbm/psm's keyword table (parse, render, defaults, the fluid set-up they imply) is plain C++ over
# lbmcore: its own LAMMPS-free target, linked by the fix and by the LAMMPS-free case model (case/).
add_library(runout_fix_params STATIC lbm_psm_params.cpp)
target_include_directories(runout_fix_params PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(runout_fix_params PUBLIC runout::lbmcore)

add_library(runout_lammps_fix STATIC register_styles.cpp fix_runout_guard.cpp fix_lbm_psm.cpp
                                     fix_rolling_history.cpp fix_psm_cuts.cpp)
# BEFORE: the shim's fmt/format.h must be found ahead of any other fmt (docs/LAMMPS.md).
target_include_directories(runout_lammps_fix BEFORE PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/shim)
target_include_directories(runout_lammps_fix PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(runout_lammps_fix PUBLIC runout_fix_params LAMMPS::lammps MPI::MPI_CXX runout::lbmcore)
