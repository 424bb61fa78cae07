# lbmcore: D2Q9 lattice Boltzmann library (no LAMMPS, SQLite or JSON inside).
# Works as add_subdirectory(lbmcore) from the top-level project and standalone:
#   cmake -S lbmcore -B /tmp/build-lbmcore && cmake --build /tmp/build-lbmcore -j1 && ctest --test-dir /tmp/build-lbmcore
cmake_minimum_required(VERSION 3.18)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(lbmcore VERSION 0.1.0 DESCRIPTION "D2Q9 lattice Boltzmann library" LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  add_compile_options(-Wall -Wextra)
  find_package(GTest)
  find_package(OpenMP)
  enable_testing()
endif()

add_library(lbmcore STATIC
  src/benchmark.cpp
  src/checkpoint.cpp
  src/disc_coverage.cpp
  src/ibb.cpp
  src/psm.cpp
  src/solver.cpp
  src/units.cpp
  src/vtk_writer.cpp)
add_library(runout::lbmcore ALIAS lbmcore)
target_include_directories(lbmcore PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(lbmcore PUBLIC cxx_std_17)
# The kernels vectorise only without errno side effects of sqrt (Smagorinsky); lbmcore never reads errno.
# -fno-trapping-math lets the compiler hoist the operators' per-step constants (1/tau, s_e/36, ...) out of
# the vector loop (a division might trap otherwise); lbmcore never enables floating-point traps. Neither
# option changes a result.
target_compile_options(lbmcore PRIVATE -fno-math-errno -fno-trapping-math)
option(LBMCORE_NATIVE "Compile lbmcore for the build machine's CPU (-march=native)" ON)
if(LBMCORE_NATIVE)
  target_compile_options(lbmcore PRIVATE -march=native)
endif()
# collision.hpp (public) includes simd.hpp, whose 8-wide vector types appear in always-inline functions
# only. A consumer compiled without AVX-512 gets GCC's -Wpsabi note that passing such a type by value would
# change the ABI: nothing crosses a translation unit by value, so the note is silenced for consumers.
target_compile_options(lbmcore INTERFACE -Wno-psabi)
if(OpenMP_CXX_FOUND)
  target_link_libraries(lbmcore PUBLIC OpenMP::OpenMP_CXX)
else()
  # Without OpenMP the "#pragma omp" lines are simply ignored.
  target_compile_options(lbmcore PRIVATE -Wno-unknown-pragmas)
endif()

if(GTest_FOUND OR TARGET GTest::gtest_main)
  add_subdirectory(tests)
endif()
