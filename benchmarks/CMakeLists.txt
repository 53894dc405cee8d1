# Benchmarks (-DPWCLO_BUILD_BENCHMARKS=ON): figures, never timed tests.
#   bench_pwclo_forward   the full network's forward split by stage, FPS and kNN alone, FLOP rate
add_executable(bench_pwclo_forward bench_pwclo_forward.cpp)
target_link_libraries(bench_pwclo_forward PRIVATE pwclo_core pwclo::torch)
pwclo_use_torch_pch(bench_pwclo_forward)
set_source_files_properties(bench_pwclo_forward.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS OFF)
