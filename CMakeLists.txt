cmake_minimum_required(VERSION 3.25)
project(identune
  VERSION 0.1.0
  DESCRIPTION "System identification and refined-PID design with exact deadtime"
  LANGUAGES CXX)

# Strict warnings and sanitizers live in CMakePresets.json, not here.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(IDENTUNE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(IDENTUNE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(IDENTUNE_BUILD_FUZZ "Build the libFuzzer targets (clang only; the fuzz preset)" OFF)
# The Python package (python/): AUTO builds it when Python's headers and pybind11 are found.
set(IDENTUNE_BUILD_PYTHON AUTO CACHE STRING "Build the Python package: ON, OFF or AUTO")
set_property(CACHE IDENTUNE_BUILD_PYTHON PROPERTY STRINGS ON OFF AUTO)

include(GNUInstallDirs)
include(cmake/identuneLibrary.cmake)

# Every dependency is a Debian package found through its own CMake config.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# matio (MATLAB .mat files, ident/mat_reader.h; HDF5 for v7.3) ships no CMake config:
# pkg-config finds it, as the target PkgConfig::MATIO.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(ZLIB REQUIRED)
set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)

add_subdirectory(analysis)
add_subdirectory(ident)
add_subdirectory(design)
add_subdirectory(workflow)
add_subdirectory(cli)
if(NOT IDENTUNE_BUILD_PYTHON STREQUAL "OFF")
  # FindPython (not pybind11's older FindPythonInterp): Python_EXECUTABLE picks the
  # interpreter (scripts/common.sh passes Debian's /usr/bin/python3, setup.py its own).
  set(PYBIND11_FINDPYTHON ON)
  if(IDENTUNE_BUILD_PYTHON STREQUAL "ON")
    find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
    find_package(pybind11 2.10 REQUIRED CONFIG)
  else()
    find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
    if(Python_FOUND)
      find_package(pybind11 2.10 CONFIG)
    endif()
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "identune: the Python package is not built (needs python3-dev, pybind11-dev)")
  endif()
endif()
if(IDENTUNE_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
include(cmake/Tidy.cmake)

if(IDENTUNE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(IDENTUNE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# --- install: find_package(identune) for other CMake projects -----------------
include(CMakePackageConfigHelpers)
install(EXPORT identuneTargets
  NAMESPACE identune::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/identune)
configure_package_config_file(cmake/identuneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/identuneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/identune)
write_basic_package_version_file(
  ${CMAKE_CURRENT_BINARY_DIR}/identuneConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/identuneConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/identuneConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/identune)
install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
