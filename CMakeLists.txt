cmake_minimum_required(VERSION 3.18)
# Language C is enabled because Debian's PCL config pulls VTK, whose config needs MPI::MPI_C.
project(pcl_pwclo VERSION 0.1.0 LANGUAGES C CXX)

# ---------------------------------------------------------------------------------------------
# Options
# ---------------------------------------------------------------------------------------------
option(PWCLO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PWCLO_BUILD_BENCHMARKS "Build the benchmarks (Google Benchmark and the comparison)" OFF)
option(PWCLO_BUILD_EXAMPLES "Build the examples" ON)
option(PWCLO_WITH_PCL "Build the PCL adapter (pcl_pwclo); OFF builds pwclo_net and its tools alone" ON)
option(PWCLO_USE_PCH "Precompile the libtorch headers" ON)
option(PWCLO_WITH_PYTHON "Build the Python module pcl_pwclo where python3-dev and pybind11-dev are found (python/)" ON)
option(PWCLO_WITH_TCMALLOC "Link the executables with tcmalloc where found (cmake/PwcloMalloc.cmake)" ON)
set(PWCLO_SANITIZE "" CACHE STRING "Sanitizer build: '' (none), 'address' (ASan+UBSan) or 'thread' (TSan)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

include(GNUInstallDirs)
include(PwcloSanitizers)

# ---------------------------------------------------------------------------------------------
# Dependencies
# ---------------------------------------------------------------------------------------------
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nanoflann REQUIRED)          # the KD-tree behind the network's kNN (src/nn/ops.cpp)
find_package(nlohmann_json 3 REQUIRED)    # the metric report's metrics.json (src/metrics/report.cpp)
include(PwcloTorch)  # Torch::Torch-like target `pwclo::torch`, PCH helper pwclo_use_torch_pch()
include(PwcloMalloc)  # `pwclo::malloc`: tcmalloc for the executables

if(PWCLO_WITH_PCL)
  find_package(MPI COMPONENTS C)  # VTK (through PCL) refers to MPI::MPI_C
  find_package(PCL 1.10 REQUIRED COMPONENTS common io kdtree search features filters registration)
endif()

# ---------------------------------------------------------------------------------------------
# The libraries, one per dependency set, each a list of folders under src/ (the parts):
#   pwclo_base  src/{util,dataset,metrics,synth,geometric}   (no torch, no PCL)
#   pwclo_net  src/{nn,train}  (libtorch PRIVATE) and pwclo_base PUBLIC
#   pcl_pwclo   src/*.cpp (registration, refinement, registration_core), src/{io,odometry}  (PCL)
# so that a program that never touches the network does not load libtorch (1-2 s of start-up per
# process): executables link with --as-needed.
# The layout rule (docs/building.md, "Layout"): the public header include/pcl_pwclo/P.h is implemented in
# src/P.cpp; a header of src/ is internal to its library (beside its source, never installed), and
# the tests and benchmarks reach it through src/ on their include path.
# A new module is a new file, not a CMake edit.
# ---------------------------------------------------------------------------------------------
add_link_options($<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:LINKER:--as-needed>)
function(pwclo_glob_parts out)
  set(files)
  foreach(part ${ARGN})
    file(GLOB part_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${part}/*.cpp)
    list(APPEND files ${part_files})
  endforeach()
  set(${out} ${files} PARENT_SCOPE)
endfunction()
pwclo_glob_parts(PWCLO_BASE_SOURCES util dataset metrics synth geometric)
pwclo_glob_parts(PWCLO_NET_SOURCES nn train)
if(NOT PWCLO_NET_SOURCES)
  set(PWCLO_NET_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cmake/empty.cpp)
endif()

add_library(pwclo_base SHARED ${PWCLO_BASE_SOURCES})
add_library(pcl_pwclo::pwclo_base ALIAS pwclo_base)
target_include_directories(pwclo_base PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(pwclo_base PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(pwclo_base PUBLIC Eigen3::Eigen Threads::Threads PRIVATE nlohmann_json::nlohmann_json nanoflann::nanoflann)
target_compile_definitions(pwclo_base PRIVATE
  PWCLO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  PWCLO_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/pcl_pwclo")
set_target_properties(pwclo_base PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

add_library(pwclo_net SHARED ${PWCLO_NET_SOURCES})
add_library(pcl_pwclo::pwclo_net ALIAS pwclo_net)
target_link_libraries(pwclo_net PUBLIC pwclo_base PRIVATE pwclo::torch nanoflann::nanoflann)
target_include_directories(pwclo_net PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(pwclo_net PRIVATE
  PWCLO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  PWCLO_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/pcl_pwclo")
if(PWCLO_TORCH_HAS_CUDA)
  target_compile_definitions(pwclo_net PRIVATE PWCLO_WITH_CUDA=1)
endif()
# c10d's Gloo process group (distributed training on the CPU): Debian's libtorch needs libgloo and
# USE_C10D_GLOO; an upstream libtorch bundles Gloo.
find_library(PWCLO_GLOO_LIBRARY gloo)
if(PWCLO_GLOO_LIBRARY OR Torch_FOUND AND EXISTS "${TORCH_INSTALL_PREFIX}/include/gloo")
  target_compile_definitions(pwclo_net PRIVATE PWCLO_WITH_GLOO=1 USE_C10D_GLOO=1)
  if(PWCLO_GLOO_LIBRARY)
    target_link_libraries(pwclo_net PRIVATE ${PWCLO_GLOO_LIBRARY})
  endif()
  message(STATUS "distributed training: c10d Gloo")
endif()
pwclo_use_torch_pch(pwclo_net)
set_target_properties(pwclo_net PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

# ---------------------------------------------------------------------------------------------
# pcl_pwclo: the PCL adapter (registration, PCD/PLY input, baselines)
# ---------------------------------------------------------------------------------------------
if(PWCLO_WITH_PCL)
  file(GLOB PWCLO_PCL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  pwclo_glob_parts(PWCLO_PCL_PART_SOURCES io odometry)
  list(APPEND PWCLO_PCL_SOURCES ${PWCLO_PCL_PART_SOURCES})
  add_library(pcl_pwclo SHARED ${PWCLO_PCL_SOURCES})
  add_library(pcl_pwclo::pcl_pwclo ALIAS pcl_pwclo)
  target_include_directories(pcl_pwclo PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    ${PCL_INCLUDE_DIRS})
  target_include_directories(pcl_pwclo PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(pcl_pwclo PUBLIC pwclo_net ${PCL_LIBRARIES})
  target_compile_definitions(pcl_pwclo PUBLIC ${PCL_DEFINITIONS})
  set_target_properties(pcl_pwclo PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
endif()

# ---------------------------------------------------------------------------------------------
# Command-line tools: src/tools/net/<name>.cpp (no PCL) and src/tools/pcl/<name>.cpp (PCL).
# Each file is one executable named after it.
# ---------------------------------------------------------------------------------------------
function(pwclo_add_tools dir)
  file(GLOB tool_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/tools/${dir}/*.cpp)
  foreach(src ${tool_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${ARGN} CLI11::CLI11 pwclo::malloc)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)  # tools/tool_main.h
    set_target_properties(${name} PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endforeach()
endfunction()
pwclo_add_tools(net pwclo_net)
if(PWCLO_WITH_PCL)
  pwclo_add_tools(pcl pcl_pwclo)
endif()

if(PWCLO_BUILD_EXAMPLES AND PWCLO_WITH_PCL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
if(PWCLO_WITH_PYTHON AND PWCLO_WITH_PCL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/python/CMakeLists.txt)
  add_subdirectory(python)
endif()
if(PWCLO_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()
if(PWCLO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

# ---------------------------------------------------------------------------------------------
# Install and package config: find_package(pcl_pwclo) -> pcl_pwclo::pcl_pwclo, pcl_pwclo::pwclo_net
# ---------------------------------------------------------------------------------------------
set(PWCLO_EXPORT_TARGETS pwclo_base pwclo_net)
if(PWCLO_WITH_PCL)
  list(APPEND PWCLO_EXPORT_TARGETS pcl_pwclo)
endif()
# Installed from any prefix, the libraries find each other beside themselves and the tools find
# them in ../lib: no LD_LIBRARY_PATH (test/package runs a downstream program without it).
set_target_properties(${PWCLO_EXPORT_TARGETS} PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS ${PWCLO_EXPORT_TARGETS} EXPORT pcl_pwcloTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The installed headers: everything under include/ (the public API; the libtorch modules are
# internal to pwclo_net and live in src/nn and src/train). A public header must compile with what
# find_package(pcl_pwclo) gives a downstream project (Eigen, and PCL for the adapter), so one that
# includes libtorch is a configuration error (test/package compiles each installed header alone).
file(GLOB_RECURSE PWCLO_HEADERS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/include CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/include/pcl_pwclo/*.h ${CMAKE_CURRENT_SOURCE_DIR}/include/pcl_pwclo/*.hpp)
foreach(header ${PWCLO_HEADERS})
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/${header} torch_includes REGEX "^#include [<\"](torch|ATen|c10)/")
  if(torch_includes)
    message(FATAL_ERROR "include/${header} includes libtorch (${torch_includes}): a public header "
      "must not; move it beside its source under src/ (docs/building.md, \"Layout\")")
  endif()
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/${header} pcl_includes REGEX "^#include [<\"]pcl/")
  if(pcl_includes AND NOT PWCLO_WITH_PCL)
    continue()
  endif()
  get_filename_component(dir ${header} DIRECTORY)
  install(FILES include/${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir})
endforeach()
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pcl_pwclo/models
  FILES_MATCHING PATTERN "*.pwclo" PATTERN "training" EXCLUDE)  # training states stay in the source tree
install(EXPORT pcl_pwcloTargets NAMESPACE pcl_pwclo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_pwclo)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/pcl_pwcloConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/pcl_pwcloConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_pwclo)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pcl_pwcloConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pcl_pwcloConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/pcl_pwcloConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_pwclo)
