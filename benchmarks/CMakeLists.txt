# Benchmarks (-DPWCLO_BUILD_BENCHMARKS=ON): figures, never timed tests.
#   bench_pwclo_forward   the full network's forward split by stage, FPS and kNN alone, FLOP rate
add_executable(bench_pwclo_forward bench_pwclo_forward.cpp)
target_link_libraries(bench_pwclo_forward PRIVATE pwclo_net pwclo::torch pwclo::malloc)
target_include_directories(bench_pwclo_forward PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the internal nn/ headers
pwclo_use_torch_pch(bench_pwclo_forward)
set_source_files_properties(bench_pwclo_forward.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS OFF)

#   bench_train_step      one training step split into forward stages, loss, backward, Adam; the loader
add_executable(bench_train_step bench_train_step.cpp)
target_link_libraries(bench_train_step PRIVATE pwclo_net pwclo::torch pwclo::malloc)
target_include_directories(bench_train_step PRIVATE ${PROJECT_SOURCE_DIR}/src)
pwclo_use_torch_pch(bench_train_step)
set_source_files_properties(bench_train_step.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS OFF)
set_target_properties(bench_train_step PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)

#   bench_align           single-pair alignment for PWCLO-Net and PCL's ICP, GICP, NDT: cold, repeated, reuse
if(PWCLO_WITH_PCL)
  find_package(benchmark REQUIRED)
  add_executable(bench_align bench_align.cpp)
  target_link_libraries(bench_align PRIVATE pcl_pwclo benchmark::benchmark pwclo::malloc)
  target_compile_definitions(bench_align PRIVATE PWCLO_TOOLS_DIR="${PROJECT_BINARY_DIR}")
endif()
set_target_properties(bench_pwclo_forward PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)
if(TARGET bench_align)
  set_target_properties(bench_align PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)
endif()

#   bench_refinement      this project's refinement against PCL's GICP and point-to-plane on the same pairs
if(PWCLO_WITH_PCL)
  add_executable(bench_refinement bench_refinement.cpp)
  target_link_libraries(bench_refinement PRIVATE pcl_pwclo CLI11::CLI11 pwclo::malloc)
  target_include_directories(bench_refinement PRIVATE ${PROJECT_SOURCE_DIR}/src)  # synth/world.h
  set_target_properties(bench_refinement PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)
endif()
