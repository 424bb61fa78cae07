add_executable(runout runout.cpp)
target_link_libraries(runout PRIVATE runout_collapse runout::lbmcore CLI11::CLI11)
target_compile_definitions(runout PRIVATE RUNOUT_VERSION="${PROJECT_VERSION}" RUNOUT_GIT_COMMIT="${RUNOUT_GIT_COMMIT}"
                                          RUNOUT_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_RELEASE}")
# The executable sits at build/runout (the README's commands use that path).
set_target_properties(runout PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
