# Install rules of the C++ library: the static library, the public headers and a CMake
# package, so that another project can write
#   find_package(uavform 0.1 REQUIRED)
#   target_link_libraries(app PRIVATE uavform::core)
# (docs/cpp.md). Included from the top-level CMakeLists.txt when UAVFORM_INSTALL is ON.
include(CMakePackageConfigHelpers)

set(UAVFORM_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/uavform"
    CACHE STRING "Where the uavform CMake package files are installed")

install(TARGETS uavform_core
  EXPORT uavformTargets
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}"
  INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/cpp/include/uavform"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
  FILES_MATCHING PATTERN "*.hpp")
install(EXPORT uavformTargets
  NAMESPACE uavform::
  FILE uavformTargets.cmake
  DESTINATION "${UAVFORM_INSTALL_CMAKEDIR}")

configure_package_config_file(
  "${CMAKE_CURRENT_LIST_DIR}/uavformConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/uavformConfig.cmake"
  INSTALL_DESTINATION "${UAVFORM_INSTALL_CMAKEDIR}")
# 0.x: a minor release may change the API, so only the same minor version is compatible.
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/uavformConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}"
  COMPATIBILITY SameMinorVersion)
install(FILES
  "${PROJECT_BINARY_DIR}/uavformConfig.cmake"
  "${PROJECT_BINARY_DIR}/uavformConfigVersion.cmake"
  DESTINATION "${UAVFORM_INSTALL_CMAKEDIR}")
