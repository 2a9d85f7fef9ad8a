# lieact::core — the firmware library: header-only templates plus one explicit-instantiation
# unit per module and scalar, so tests and applications do not re-instantiate Eigen-heavy code.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

file(GLOB LIEACT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lieact_core STATIC ${LIEACT_CORE_SOURCES})
add_library(lieact::core ALIAS lieact_core)
set_target_properties(lieact_core PROPERTIES EXPORT_NAME core OUTPUT_NAME lieact_core)
target_include_directories(lieact_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lieact_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:lieact_strict_warnings>)
target_compile_features(lieact_core PUBLIC cxx_std_20)
if(LIEACT_CORTEX_M)
  # Fixed-size Eigen never allocates; make any dynamic use an error at run time as well.
  target_compile_definitions(lieact_core PUBLIC EIGEN_NO_MALLOC)
endif()
if(NOT LIEACT_CORTEX_M AND NOT LIEACT_BOARD STREQUAL "linux")
  # Host library: a default assert handler (stderr + abort); boards provide their own.
  target_sources(lieact_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/host/assert_default.cpp)
endif()
add_subdirectory(mbedtls)

install(TARGETS lieact_core EXPORT lieactTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/lieact DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT lieactTargets NAMESPACE lieact:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lieact)
configure_package_config_file(cmake/lieact-config.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/lieact-config.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lieact)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lieact-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lieact-config.cmake ${CMAKE_CURRENT_BINARY_DIR}/lieact-config-version.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lieact)
