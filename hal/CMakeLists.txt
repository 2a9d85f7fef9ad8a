# lieact HAL: interfaces (header-only, may use firmware types) and one folder per backend.
add_library(lieact_hal INTERFACE)
add_library(lieact::hal ALIAS lieact_hal)
target_include_directories(lieact_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_hal INTERFACE lieact_core)

foreach(backend mock sim posix canopen socketcan bxcan mxt lwip ipv4)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${backend}/CMakeLists.txt)
    add_subdirectory(${backend})
  endif()
endforeach()
