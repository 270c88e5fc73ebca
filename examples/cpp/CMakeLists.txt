# A C++ program that uses an installed uavform (docs/cpp.md). Configure it with
#   cmake -S examples/cpp -B build/consumer -DCMAKE_PREFIX_PATH="<uavform prefix>;<Eigen prefix>"
# where <Eigen prefix> is needed only for PyPI's cmeel-eigen (`python -m cmeel cmake`).
cmake_minimum_required(VERSION 3.21)
project(uavform_consumer LANGUAGES CXX)

find_package(uavform 0.1 REQUIRED)
message(STATUS "uavform ${uavform_VERSION} from ${uavform_DIR}")

# paper_formation flies the built-in law; own_law a guidance law written here (docs/own_law.md).
foreach(program paper_formation own_law)
  add_executable(${program} ${program}.cpp)
  # uavform::core brings its headers, C++20, Eigen and Threads.
  target_link_libraries(${program} PRIVATE uavform::core)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${program} PRIVATE -Wall -Wextra -Wpedantic)
  endif()
endforeach()
