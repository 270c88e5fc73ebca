# PROJECT_IS_TOP_LEVEL needs 3.21.
cmake_minimum_required(VERSION 3.21)
project(uavform VERSION 0.1.0 LANGUAGES CXX)

option(UAVFORM_BUILD_PYTHON "Build the pybind11 module uavform._core" OFF)
option(UAVFORM_BUILD_TESTS "Build the GoogleTest suite" OFF)
option(UAVFORM_BUILD_BENCH "Build the Google Benchmark programs" OFF)
set(UAVFORM_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
# The C++ library, its headers and its CMake package (docs/cpp.md). Off inside a wheel:
# the wheel carries the Python module only.
if(PROJECT_IS_TOP_LEVEL AND NOT SKBUILD)
  set(_uavform_install_default ON)
else()
  set(_uavform_install_default OFF)
endif()
option(UAVFORM_INSTALL "Install the C++ library, headers and CMake package"
       ${_uavform_install_default})

# Build-wide choices only when uavform is the project being built, never for a parent
# project that adds it with add_subdirectory or FetchContent.
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
  endif()
  set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
endif()

# Eigen 3.4: from the system (libeigen3-dev) or from PyPI's cmeel-eigen, never vendored.
find_package(Eigen3 3.4 CONFIG QUIET)
if(NOT Eigen3_FOUND)
  find_package(Python COMPONENTS Interpreter QUIET)
  if(Python_EXECUTABLE)
    execute_process(
      COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
      OUTPUT_VARIABLE _uavform_cmeel_prefix
      OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(_uavform_cmeel_prefix)
      list(APPEND CMAKE_PREFIX_PATH "${_uavform_cmeel_prefix}")
    endif()
  endif()
  find_package(Eigen3 3.4 CONFIG REQUIRED)
endif()
message(STATUS "uavform: Eigen ${Eigen3_VERSION} from ${Eigen3_DIR}")
find_package(Threads REQUIRED)
include(GNUInstallDirs)

set(UAVFORM_WARNINGS -Wall -Wextra -Wpedantic)
if(UAVFORM_SANITIZE)
  add_compile_options(-fsanitize=${UAVFORM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${UAVFORM_SANITIZE})
  # The dense linear algebra (pole placement, LQR, the stability analysis and the covariance,
  # and the tests that check them against decompositions of their own) is built with
  # AddressSanitizer but without UndefinedBehaviorSanitizer, whose checks inside Eigen's
  # decompositions took about half of these files' compile time; Eigen's own index and size
  # assertions stay on (no NDEBUG). AddressSanitizer itself stays on everywhere: code built
  # with and without it shares Eigen's inline functions, which gives false reports.
  set(_uavform_dense_sources
    cpp/src/controllability.cpp cpp/src/laplacian_spectrum.cpp cpp/src/lqr.cpp
    cpp/src/noise_covariance.cpp cpp/src/place.cpp cpp/src/servo.cpp cpp/src/stability.cpp
    cpp/src/stability_linearization.cpp tests/cpp/controllability_test.cpp
    tests/cpp/lqr_test.cpp tests/cpp/place_test.cpp tests/cpp/stability_model_test.cpp
    tests/cpp/stability_test.cpp)
  list(TRANSFORM _uavform_dense_sources PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/")
  set_source_files_properties(${_uavform_dense_sources} PROPERTIES COMPILE_OPTIONS -fno-sanitize=undefined)
endif()

file(GLOB UAVFORM_CORE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp")
add_library(uavform_core STATIC ${UAVFORM_CORE_SOURCES})
add_library(uavform::core ALIAS uavform_core)
target_include_directories(uavform_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The headers use C++20 (std::span, std::numbers): every consumer needs it too.
target_compile_features(uavform_core PUBLIC cxx_std_20)
# ISO C++20 (no GNU dialect), and position-independent so that the Python module can
# link it.
set_target_properties(uavform_core PROPERTIES
  CXX_EXTENSIONS OFF
  POSITION_INDEPENDENT_CODE ON
  EXPORT_NAME core)
target_link_libraries(uavform_core PUBLIC Eigen3::Eigen Threads::Threads)
target_compile_options(uavform_core PRIVATE ${UAVFORM_WARNINGS})
# errno is never read; without it GCC fuses sin/cos pairs into sincos (results unchanged).
target_compile_options(uavform_core PRIVATE -fno-math-errno)

if(UAVFORM_INSTALL)
  include(cmake/uavformInstall.cmake)
endif()

if(UAVFORM_BUILD_PYTHON)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB UAVFORM_BINDING_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cpp")
  pybind11_add_module(_core ${UAVFORM_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE uavform::core)
  target_compile_options(_core PRIVATE ${UAVFORM_WARNINGS})
  target_compile_definitions(_core PRIVATE UAVFORM_VERSION="${PROJECT_VERSION}")
  install(TARGETS _core LIBRARY DESTINATION uavform)
endif()

if(UAVFORM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB UAVFORM_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/*_test.cpp")
  add_executable(uavform_tests ${UAVFORM_TEST_SOURCES})
  target_link_libraries(uavform_tests PRIVATE uavform::core GTest::gtest GTest::gtest_main)
  # The tests' own code at -O1 (the library they test keeps its build type's flags): 369 s
  # of compiler time instead of 450 s at -O3, the suite 5.6 s instead of 4.7 s
  # (docs/performance.md, "CI").
  target_compile_options(uavform_tests PRIVATE ${UAVFORM_WARNINGS} -O1)
  gtest_discover_tests(uavform_tests DISCOVERY_TIMEOUT 60)
endif()

if(UAVFORM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB UAVFORM_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp")
  foreach(src ${UAVFORM_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE uavform::core benchmark::benchmark benchmark::benchmark_main)
    target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp")
  endforeach()
endif()
