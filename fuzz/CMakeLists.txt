# libFuzzer targets for every parser of outside input, built with clang, ASan and UBSan.
# A project of its own (no torch: the parsers are compiled in directly; PCL's io library only for
# fuzz_scan_file) so that it builds in a minute or two:
#   CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz -G Ninja && ninja -C build-fuzz
#   scripts/fuzz.sh [seconds-per-target]        (builds, then runs each target)
cmake_minimum_required(VERSION 3.18)
# C: Debian's PCL config pulls VTK, whose config needs MPI::MPI_C.
project(pcl_pwclo_fuzz LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): CXX=clang++ cmake -S fuzz ...")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(MPI COMPONENTS C)
find_package(PCL 1.10 REQUIRED COMPONENTS common io)
set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
# PWCLO_FUZZ_SANITIZERS="" builds the targets with libFuzzer alone: run them under glibc's
# checking allocator (LD_PRELOAD=libc_malloc_debug.so.0 MALLOC_CHECK_=3) to catch heap overflows
# inside PCL, which is not instrumented (ASan only sees them later, as a corrupted chunk header).
set(PWCLO_FUZZ_SANITIZERS "address,undefined" CACHE STRING "sanitizers besides libFuzzer (comma-separated; empty: none)")
if(PWCLO_FUZZ_SANITIZERS STREQUAL "")
  set(SAN_LIST fuzzer)
  set(SAN_NO_LINK fuzzer-no-link)
else()
  set(SAN_LIST fuzzer,${PWCLO_FUZZ_SANITIZERS})
  set(SAN_NO_LINK fuzzer-no-link,${PWCLO_FUZZ_SANITIZERS})
endif()
set(SAN -fsanitize=${SAN_LIST} -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)

add_library(pwclo_parsers STATIC
  ${ROOT}/src/util/file_io.cpp ${ROOT}/src/util/geometry.cpp ${ROOT}/src/dataset/kitti.cpp
  ${ROOT}/src/util/logging.cpp ${ROOT}/src/util/random.cpp
  ${ROOT}/src/nn/config.cpp ${ROOT}/src/nn/weights_format.cpp)  # the weight header: no torch
target_include_directories(pwclo_parsers PUBLIC ${ROOT}/include ${ROOT}/src)
target_link_libraries(pwclo_parsers PUBLIC Eigen3::Eigen)
target_compile_options(pwclo_parsers PUBLIC -fsanitize=${SAN_NO_LINK} -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)

# readScanFile (PCD / PLY through PCL's readers, our checks around them).
add_library(pwclo_scan_io STATIC ${ROOT}/src/io/scan_io.cpp ${ROOT}/src/dataset/scan_folder.cpp)
target_include_directories(pwclo_scan_io PUBLIC ${PCL_INCLUDE_DIRS})
target_compile_definitions(pwclo_scan_io PUBLIC ${PCL_DEFINITIONS})
target_link_libraries(pwclo_scan_io PUBLIC pwclo_parsers pcl_io pcl_common)

file(GLOB targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${targets})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE pwclo_parsers)
  if(name STREQUAL "fuzz_scan_file")
    target_link_libraries(${name} PRIVATE pwclo_scan_io)
  elseif(name MATCHES "^fuzz_cli_")
    # The tools' command lines (src/tools/*/<tool>_cli.h), parsed in process.
    # (pwclo_odometry's options hold pcl_baselines.h's BaselineOptions: PCL's headers, no PCL code.)
    target_include_directories(${name} PRIVATE ${ROOT}/src/tools/net ${ROOT}/src/tools/pcl ${PCL_INCLUDE_DIRS})
    target_compile_definitions(${name} PRIVATE ${PCL_DEFINITIONS})
    target_link_libraries(${name} PRIVATE CLI11::CLI11)
  endif()
  target_compile_options(${name} PRIVATE ${SAN})
  target_link_options(${name} PRIVATE ${SAN})
endforeach()
