# The Python module pcl_pwclo (docs/python.md): the package folder pcl_pwclo/ (pure Python, the
# type stub) and the pybind11 extension pcl_pwclo._pcl_pwclo, assembled under
# ${PROJECT_BINARY_DIR}/python so that PYTHONPATH=BUILD/python imports the build tree, and installed
# into PWCLO_PYTHON_INSTALL_DIR under the prefix.
#
# The interpreter: Debian's /usr/bin/python3 unless -DPython3_EXECUTABLE=... names another, because
# the Debian packages the module and its tests use (python3-numpy, python3-pytest,
# python3-matplotlib) are installed for it, and a pyenv or virtualenv earlier on PATH lacks them.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)  # Debian's pybind11-dev: /usr/lib/cmake/pybind11
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python module: off (needs python3-dev and pybind11-dev: scripts/install-deps.sh)")
  set(PWCLO_PYTHON_BUILT OFF PARENT_SCOPE)
  return()
endif()

# Where `cmake --install` puts the package, relative to the prefix: the folder Debian's python3
# searches for that prefix (site.getsitepackages([prefix]); sys.path holds
# /usr/local/lib/python3.X/dist-packages for /usr/local, /usr/lib/python3/dist-packages for /usr).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(pwclo_python_default_dir lib/python3/dist-packages)
else()
  set(pwclo_python_default_dir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(PWCLO_PYTHON_INSTALL_DIR ${pwclo_python_default_dir} CACHE STRING
  "Install folder of the Python package pcl_pwclo, relative to the prefix")

set(pkg_dir ${PROJECT_BINARY_DIR}/python/pcl_pwclo)
pybind11_add_module(_pcl_pwclo MODULE ${CMAKE_CURRENT_SOURCE_DIR}/src/module.cpp)
target_link_libraries(_pcl_pwclo PRIVATE pcl_pwclo)
# pybind11 hides the module's symbols; PCL's headers need their own definitions (pcl_pwclo PUBLIC).
file(RELATIVE_PATH pwclo_python_rpath /prefix/${PWCLO_PYTHON_INSTALL_DIR}/pcl_pwclo /prefix/${CMAKE_INSTALL_LIBDIR})
set_target_properties(_pcl_pwclo PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${pkg_dir}
  INSTALL_RPATH "$ORIGIN/${pwclo_python_rpath}")  # the installed libpcl_pwclo, no LD_LIBRARY_PATH

# The pure-Python files, copied beside the extension at build time (a change rebuilds the copy).
file(GLOB pwclo_python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pcl_pwclo/*.py
  ${CMAKE_CURRENT_SOURCE_DIR}/pcl_pwclo/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/pcl_pwclo/py.typed)
set(copied)
foreach(f ${pwclo_python_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${pkg_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${pkg_dir}/${name}
    DEPENDS ${f} COMMENT "python/pcl_pwclo/${name}")
  list(APPEND copied ${pkg_dir}/${name})
endforeach()
add_custom_target(pwclo_python_files ALL DEPENDS ${copied})
add_dependencies(_pcl_pwclo pwclo_python_files)
# The interpreter the module was built for, for scripts/test.sh's pytest step.
file(WRITE ${PROJECT_BINARY_DIR}/python/interpreter.txt "${Python3_EXECUTABLE}\n")

install(TARGETS _pcl_pwclo LIBRARY DESTINATION ${PWCLO_PYTHON_INSTALL_DIR}/pcl_pwclo)
install(FILES ${pwclo_python_files} DESTINATION ${PWCLO_PYTHON_INSTALL_DIR}/pcl_pwclo)
message(STATUS "Python module: ${Python3_EXECUTABLE} (${Python3_VERSION}), installed into <prefix>/${PWCLO_PYTHON_INSTALL_DIR}")
set(PWCLO_PYTHON_BUILT ON PARENT_SCOPE)
