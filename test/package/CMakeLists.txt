# A downstream project: find_package(pcl_pwclo) from an install prefix, link pcl_pwclo::pcl_pwclo.
cmake_minimum_required(VERSION 3.18)
project(pwclo_downstream LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(pcl_pwclo REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE pcl_pwclo::pcl_pwclo)
