# A C++ program that uses an installed uavform (docs/cpp.md). Configure it with
#   cmake -S examples/cpp -B build/consumer -DCMAKE_PREFIX_PATH="<uavform prefix>;<Eigen prefix>"
# where <Eigen prefix> is needed only for PyPI's cmeel-eigen (`python -m cmeel cmake`).
cmake_minimum_required(VERSION 3.21)
project(uavform_consumer LANGUAGES CXX)

find_package(uavform 0.1 REQUIRED)
message(STATUS "uavform ${uavform_VERSION} from ${uavform_DIR}")

add_executable(paper_formation paper_formation.cpp)
# uavform::core brings its headers, C++20, Eigen and Threads.
target_link_libraries(paper_formation PRIVATE uavform::core)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(paper_formation PRIVATE -Wall -Wextra -Wpedantic)
endif()
