# Perception and attention (host/perception, host/attention) and lieact_attention: need OpenCV
# (Debian libopencv-dev, host/tools/install-deps.sh). Host builds only; without OpenCV they are
# skipped with a message, and board presets never get here (host/CMakeLists.txt returns first).
option(LIEACT_VISION "Build the OpenCV perception and attention tools (host)" ON)
if(NOT LIEACT_VISION)
  return()
endif()
if(LIEACT_SANITIZE)
  # The suites are NO_SANITIZE (video decoding in uninstrumented FFmpeg is several times
  # slower under ASan); building the library there would only cost CI time.
  message(STATUS "lieact host: perception and attention not built in sanitizer builds")
  return()
endif()
find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs video videoio objdetect features2d calib3d)
if(NOT OpenCV_FOUND)
  message(STATUS "lieact host: OpenCV not found (host/tools/install-deps.sh); perception and attention skipped")
  return()
endif()
add_library(lieact_host_vision STATIC
  perception/flow.cpp perception/regions.cpp
  attention/attention_map.cpp attention/faces.cpp attention/pipeline.cpp attention/workspace.cpp)
add_library(lieact::host_vision ALIAS lieact_host_vision)
target_include_directories(lieact_host_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(lieact_host_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
find_package(Threads REQUIRED)
target_link_libraries(lieact_host_vision PUBLIC lieact::core ${OpenCV_LIBS} Threads::Threads PRIVATE lieact_test_warnings)
# Tools and tests use the vision data from the Debian packages' installed paths.
set(LIEACT_OPENCV_DATA "/usr/share/doc/opencv-doc/examples/data" CACHE PATH "opencv-doc example data (videos, stills)")
set(LIEACT_OPENCV_CASCADES "/usr/share/opencv4" CACHE PATH "opencv-data cascades")
set(LIEACT_VISP_IMAGES "/usr/share/visp-images-data/ViSP-images" CACHE PATH "visp-images-data stills")
add_executable(lieact_attention tools/lieact_attention.cpp)
target_compile_definitions(lieact_attention PRIVATE
  LIEACT_DEFAULT_CASCADE="${LIEACT_OPENCV_CASCADES}/haarcascades/haarcascade_frontalface_default.xml")
target_link_libraries(lieact_attention PRIVATE lieact_host_vision lieact_host_cli lieact_test_warnings)
# The workspace unit's benchmark (tests/bench/run-perception-bench.sh).
add_executable(lieact_workspace_bench tools/lieact_workspace_bench.cpp)
target_link_libraries(lieact_workspace_bench PRIVATE lieact_host_vision lieact_host_cli lieact_test_warnings)
