# Fluid-only scenes from JSON (`runout fluid`): the scene model and its runner. JSON lives here, not in lbmcore.
add_library(runout_fluidscene STATIC scene.cpp run_scene.cpp permeability.cpp)
target_include_directories(runout_fluidscene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(runout_fluidscene PUBLIC runout::lbmcore runout_common nlohmann_json::nlohmann_json)
