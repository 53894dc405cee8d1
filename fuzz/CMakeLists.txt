# libFuzzer targets for every parser of outside input, built with clang, ASan and UBSan.
# A project of its own (no torch, no PCL: the parsers are compiled in directly) so that it builds
# in seconds:
#   CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz -G Ninja && ninja -C build-fuzz
#   scripts/fuzz.sh [seconds-per-target]        (builds, then runs each target)
cmake_minimum_required(VERSION 3.18)
project(pcl_pwclo_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): CXX=clang++ cmake -S fuzz ...")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(SAN -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)

add_library(pwclo_parsers STATIC
  ${ROOT}/src/core/file_io.cpp ${ROOT}/src/core/geometry.cpp ${ROOT}/src/core/kitti.cpp
  ${ROOT}/src/core/logging.cpp ${ROOT}/src/core/random.cpp)
target_include_directories(pwclo_parsers PUBLIC ${ROOT}/include)
target_link_libraries(pwclo_parsers PUBLIC Eigen3::Eigen)
target_compile_options(pwclo_parsers PUBLIC -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)

file(GLOB targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${targets})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE pwclo_parsers)
  target_compile_options(${name} PRIVATE ${SAN})
  target_link_options(${name} PRIVATE ${SAN})
endforeach()
