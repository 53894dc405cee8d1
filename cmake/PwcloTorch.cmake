# libtorch for pwclo_net.
#
# Provides the interface target `pwclo::torch` and the function `pwclo_use_torch_pch(target)`.
# Looks for an upstream/Debian TorchConfig.cmake first (give -DTorch_DIR=... for a CUDA libtorch
# 2.x, e.g. `python3 -c 'import torch; print(torch.utils.cmake_prefix_path)'`), then for Debian's
# plain layout (/usr/include/torch, libtorch.so, libtorch_cpu.so, libc10.so).

find_package(Torch CONFIG QUIET)
add_library(pwclo_torch INTERFACE)
add_library(pwclo::torch ALIAS pwclo_torch)

if(Torch_FOUND)
  message(STATUS "libtorch: TorchConfig.cmake (${Torch_DIR})")
  target_link_libraries(pwclo_torch INTERFACE ${TORCH_LIBRARIES})
  target_include_directories(pwclo_torch SYSTEM INTERFACE ${TORCH_INCLUDE_DIRS})
  if(TORCH_CXX_FLAGS)
    separate_arguments(_pwclo_torch_flags UNIX_COMMAND "${TORCH_CXX_FLAGS}")
    target_compile_options(pwclo_torch INTERFACE ${_pwclo_torch_flags})
  endif()
else()
  find_path(PWCLO_TORCH_INCLUDE_DIR torch/torch.h
    PATHS /usr/include /usr/include/torch/csrc/api/include
    PATH_SUFFIXES torch/csrc/api/include)
  find_path(PWCLO_ATEN_INCLUDE_DIR ATen/ATen.h PATHS /usr/include)
  find_library(PWCLO_TORCH_LIBRARY torch)
  find_library(PWCLO_TORCH_CPU_LIBRARY torch_cpu)
  find_library(PWCLO_C10_LIBRARY c10)
  if(NOT PWCLO_TORCH_INCLUDE_DIR OR NOT PWCLO_TORCH_CPU_LIBRARY OR NOT PWCLO_C10_LIBRARY)
    message(FATAL_ERROR
      "libtorch not found. On Debian run `sudo scripts/install-deps.sh` (installs libtorch-dev); "
      "for an upstream libtorch pass -DTorch_DIR=<libtorch>/share/cmake/Torch.")
  endif()
  message(STATUS "libtorch: Debian layout (${PWCLO_TORCH_CPU_LIBRARY})")
  target_include_directories(pwclo_torch SYSTEM INTERFACE ${PWCLO_ATEN_INCLUDE_DIR} ${PWCLO_TORCH_INCLUDE_DIR})
  target_link_libraries(pwclo_torch INTERFACE ${PWCLO_TORCH_LIBRARY} ${PWCLO_TORCH_CPU_LIBRARY} ${PWCLO_C10_LIBRARY})
endif()

# Is this libtorch built with CUDA? (upstream config defines CUDA targets; Debian's is CPU-only)
set(PWCLO_TORCH_HAS_CUDA OFF)
if(TARGET torch_cuda OR TARGET c10_cuda OR CUDA_FOUND)
  set(PWCLO_TORCH_HAS_CUDA ON)
endif()
message(STATUS "libtorch with CUDA: ${PWCLO_TORCH_HAS_CUDA}")

# Precompiled header for the torch translation units. Sources of `target` under src/nn,
# src/train, test/nn and test/train use it; the rest skip it (they never include torch).
set(PWCLO_TORCH_PCH_HEADER ${CMAKE_CURRENT_LIST_DIR}/../src/nn/torch_pch.h)
function(pwclo_use_torch_pch target)
  if(NOT PWCLO_USE_PCH)
    return()
  endif()
  target_precompile_headers(${target} PRIVATE ${PWCLO_TORCH_PCH_HEADER})
  get_target_property(_srcs ${target} SOURCES)
  foreach(_s ${_srcs})
    if(NOT _s MATCHES "/(nn|train)/")
      set_source_files_properties(${_s} TARGET_DIRECTORY ${target} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
    endif()
  endforeach()
endfunction()
