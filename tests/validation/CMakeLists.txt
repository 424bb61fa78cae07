# Fluid scenes (tests/validation/*.json) run through the scene library and `runout fluid`: physics against
# analytic/published values (label validation), refusals of bad scenes and the CLI outputs (label quick).
add_executable(test_fluid_scenes test_fluid_scenes.cpp)
target_link_libraries(test_fluid_scenes PRIVATE runout_fluidscene GTest::gtest GTest::gtest_main)
target_compile_definitions(test_fluid_scenes PRIVATE RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                     RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_fluid_scenes runout)
gtest_discover_tests(test_fluid_scenes TEST_FILTER "FluidScenePhysics*" PROPERTIES LABELS validation
                     DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_fluid_scenes TEST_FILTER "*FluidSceneInput*:FluidSceneCli*" TEST_SUFFIX ""
                     PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# The permeability measurement (`runout fluid permeability`): square arrays of discs against Sangani & Acrivos
# 1982 (validation), refusals and the JSON output (quick).
add_executable(test_permeability test_permeability.cpp)
target_link_libraries(test_permeability PRIVATE runout_fluidscene GTest::gtest GTest::gtest_main)
target_include_directories(test_permeability PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_permeability PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_permeability runout)
gtest_discover_tests(test_permeability TEST_FILTER "PermeabilityPhysics*" PROPERTIES LABELS validation
                     DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_permeability TEST_FILTER "PermeabilityCli*" TEST_SUFFIX "" PROPERTIES LABELS quick
                     DISCOVERY_TIMEOUT 60)
