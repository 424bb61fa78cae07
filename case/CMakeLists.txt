# The collapse case without LAMMPS: the case model and its parameter table, identity (canonical JSON,
# SHA-256), geometry, grain sizes, contact-law arithmetic, the DEM parameters, the deposition, the
# measurements on plain arrays, the fluid plan (with fix lbm/psm's keyword table, runout_fix_params) and
# the checkpoint manifest. The campaigns plan, hash and resume cases with it and never link LAMMPS
# (test Layers.NoLammpsBelowTheCampaigns).
add_library(runout_case STATIC
  case_spec.cpp case_identity.cpp contact_law.cpp grain_sizes.cpp deposition.cpp measure.cpp dem_setup.cpp
  fluid_plan.cpp checkpoint_manifest.cpp estimate.cpp column_file.cpp crosscheck.cpp)
target_include_directories(runout_case PUBLIC ${PROJECT_SOURCE_DIR})
# runout_fix_params brings lbmcore and its OpenMP flags: omp_threads_here() (checkpoint_manifest.cpp)
# reports the threads a fluid step uses.
target_link_libraries(runout_case PUBLIC runout_common runout_fix_params nlohmann_json::nlohmann_json)
