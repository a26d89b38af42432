cmake_minimum_required(VERSION 3.16)
project(formation VERSION 0.1.0 DESCRIPTION "RBF-BSMC formation control for quadrotors (Bui & Phung 2024)" LANGUAGES CXX)

# Top-level detection: tests, apps, benchmarks and install rules are on only when this is
# the project being built, not when a consumer pulls it in with add_subdirectory().
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(FORMATION_IS_TOP_LEVEL ON)
else()
  set(FORMATION_IS_TOP_LEVEL OFF)
endif()

# The tests and the benchmarks are on by default when their packages (Catch2 2.x, Google
# Benchmark) are found: a machine with only the program's packages (scripts/install_deps.sh
# --program) configures and builds formation_sim. Where a package is missing, configure says so
# and checks again next time (nothing is cached); -DFORMATION_BUILD_TESTS=ON (as CI gives)
# makes a missing package an error.
if(FORMATION_IS_TOP_LEVEL AND NOT DEFINED CACHE{FORMATION_BUILD_TESTS})
  find_package(Catch2 2 QUIET)
  if(NOT Catch2_FOUND)
    set(FORMATION_BUILD_TESTS OFF)
    message(STATUS "formation: Catch2 2.x not found: the tests are not built "
                   "(apt-get install catch2, or bash scripts/install_deps.sh)")
  endif()
endif()
if(FORMATION_IS_TOP_LEVEL AND NOT DEFINED CACHE{FORMATION_BUILD_BENCHMARKS})
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    set(FORMATION_BUILD_BENCHMARKS OFF)
    message(STATUS "formation: Google Benchmark not found: the benchmarks are not built "
                   "(apt-get install libbenchmark-dev, or bash scripts/install_deps.sh)")
  endif()
endif()
option(FORMATION_BUILD_TESTS "Build the Catch2 tests" ${FORMATION_IS_TOP_LEVEL})
option(FORMATION_BUILD_APPS "Build formation_sim (needs yaml-cpp)" ${FORMATION_IS_TOP_LEVEL})
option(FORMATION_BUILD_BENCHMARKS "Build the Google Benchmark programs (not run by ctest)" ${FORMATION_IS_TOP_LEVEL})
option(FORMATION_BUILD_EXAMPLES "Build examples/flight_stack (the controller in a flight stack's loop)" ${FORMATION_IS_TOP_LEVEL})
option(FORMATION_INSTALL "Generate install rules" ${FORMATION_IS_TOP_LEVEL})
# The controllers of a test build (tests/controllers/formation_test_controllers.hpp: pd_test,
# a plain PD law) registered in every target of this build folder: the program, the Python
# module and the tests fly them as any other controller (include/formation/registry.hpp). On by
# default with the tests; pip's build, a consumer's and a build without the tests have the
# library's six controllers only.
option(FORMATION_TEST_CONTROLLERS "Register the test-only controllers of tests/controllers/ (pd_test)" ${FORMATION_BUILD_TESTS})
if(FORMATION_TEST_CONTROLLERS)
  add_compile_definitions(FORMATION_TEST_CONTROLLERS)
  include_directories(${CMAKE_CURRENT_SOURCE_DIR}/tests/controllers)
endif()
# Sanitizers for a whole build folder (CI: -DFORMATION_SANITIZE=address,undefined in build-asan/).
set(FORMATION_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for every target (e.g. address,undefined)")
# libFuzzer targets in fuzz/ (clang only; a build folder of their own, see fuzz/README.md).
option(FORMATION_BUILD_FUZZERS "Build the libFuzzer targets of fuzz/ (clang)" OFF)

if(FORMATION_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# ---- the library: header-only, its only dependency is Eigen -------------------------------
add_library(formation INTERFACE)
add_library(formation::formation ALIAS formation)
target_include_directories(formation INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(formation INTERFACE Eigen3::Eigen)
target_compile_features(formation INTERFACE cxx_std_17)

# Warnings for the project's own compiled targets (not imposed on consumers).
add_library(formation_warnings INTERFACE)
target_compile_options(formation_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)

if(FORMATION_SANITIZE)
  add_compile_options(-fsanitize=${FORMATION_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${FORMATION_SANITIZE})
endif()
if(FORMATION_BUILD_FUZZERS)
  # Coverage for libFuzzer in the loaders' code; the targets link the fuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FORMATION_BUILD_APPS)
  add_subdirectory(src)
  add_subdirectory(apps)
endif()
if(FORMATION_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# ---- the Python module `formation` (pybind11 from Debian, Debian's /usr/bin/python3) -------
# On by default when pybind11 is found; it needs the program's code (FORMATION_BUILD_APPS).
# Not found: off for this configure only (checked again next time, as the tests' packages).
set(FORMATION_PYTHON_DEFAULT OFF)
if(FORMATION_IS_TOP_LEVEL AND FORMATION_BUILD_APPS AND NOT DEFINED CACHE{FORMATION_BUILD_PYTHON})
  include(cmake/FormationPython.cmake)
  formation_find_python(FORMATION_PYTHON_DEFAULT)
  if(NOT FORMATION_PYTHON_DEFAULT)
    set(FORMATION_BUILD_PYTHON OFF)
  endif()
endif()
option(FORMATION_BUILD_PYTHON "Build the Python module formation (needs pybind11-dev, python3-dev)" ${FORMATION_PYTHON_DEFAULT})
if(FORMATION_BUILD_PYTHON AND NOT FORMATION_BUILD_APPS)
  message(FATAL_ERROR "formation: FORMATION_BUILD_PYTHON needs FORMATION_BUILD_APPS (the module wraps the program's code)")
endif()

if(FORMATION_BUILD_TESTS)
  enable_testing()
endif()
if(FORMATION_BUILD_PYTHON)
  if(NOT COMMAND formation_find_python)
    include(cmake/FormationPython.cmake)
  endif()
  formation_find_python(_formation_python_found REQUIRED)
  add_subdirectory(python)
endif()

if(FORMATION_BUILD_EXAMPLES)
  add_subdirectory(examples/flight_stack)
endif()

if(FORMATION_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(FORMATION_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# ---- install: headers, exported targets, config and version files -------------------------
if(FORMATION_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS formation EXPORT formationTargets)
  install(DIRECTORY include/formation DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT formationTargets
    NAMESPACE formation::
    DESTINATION ${CMAKE_INSTALL_DATADIR}/formation/cmake)
  configure_package_config_file(cmake/formationConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/formationConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/formation/cmake)
  # Header-only and architecture-independent: any pointer size may consume it.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/formationConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES
    ${CMAKE_CURRENT_BINARY_DIR}/formationConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/formationConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_DATADIR}/formation/cmake)
  if(FORMATION_BUILD_APPS)  # when it was built (the headers and the package above always)
    install(TARGETS formation_sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
  endif()
endif()
