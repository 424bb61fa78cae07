# Measurements that inform lbmcore's design; not part of the solver (bench/README.md).
add_executable(runout_bench_aa_streaming aa_streaming.cpp)
target_link_libraries(runout_bench_aa_streaming PRIVATE lbmcore)
# Compiled like lbmcore's kernels (its -march=native is private to the library), so that the two schemes
# run the same vector code.
if(LBMCORE_NATIVE)
  target_compile_options(runout_bench_aa_streaming PRIVATE -march=native)
endif()
