# One GoogleTest executable per test file, named after it:
#   test/base/*.cpp   pwclo_base only (no torch: scripts/sanitize-fast.sh builds them without it)
#   test/nn/*.cpp, test/train/*.cpp   pwclo_net + libtorch
#   test/pcl/*.cpp    pcl_pwclo (PCL)
# so a new suite is a new file, not a CMake edit.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(pwclo_test_common INTERFACE)
# the internal headers beside their sources (src/): the tests reach into the parts
target_include_directories(pwclo_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(pwclo_test_common INTERFACE
  PWCLO_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  PWCLO_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  PWCLO_TOOLS_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(pwclo_test_common INTERFACE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)

# One precompiled libtorch header for every test of nn/ and train/ (they share their flags and
# link the same targets), reused by each instead of a ~540 MB copy of it per test. Its owner is an
# executable like them, so that it is compiled with their flags (-fPIE included).
if(PWCLO_USE_PCH)
  add_executable(pwclo_test_torch_pch ${CMAKE_CURRENT_SOURCE_DIR}/common/torch_pch_unit.cpp)
  target_link_libraries(pwclo_test_torch_pch PRIVATE pwclo_test_common pwclo_net pwclo::torch pwclo::malloc)
  target_precompile_headers(pwclo_test_torch_pch PRIVATE ${PWCLO_TORCH_PCH_HEADER})
endif()

function(pwclo_add_tests dir)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  foreach(src ${test_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE pwclo_test_common ${ARGN} pwclo::malloc)
    if(PWCLO_USE_PCH AND (dir STREQUAL "nn" OR dir STREQUAL "train"))
      target_precompile_headers(${name} REUSE_FROM pwclo_test_torch_pch)
    endif()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${dir})
  endforeach()
endfunction()

pwclo_add_tests(base pwclo_base)
pwclo_add_tests(nn pwclo_net pwclo::torch)
pwclo_add_tests(train pwclo_net pwclo::torch)
if(PWCLO_WITH_PCL)
  pwclo_add_tests(pcl pcl_pwclo)
endif()

# The installed package works for a downstream project (configure, build, run).
if(PWCLO_WITH_PCL)
  add_test(NAME package_downstream_project
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/run.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(package_downstream_project PROPERTIES LABELS package TIMEOUT 600)
endif()
