# Perception and attention (host/perception, host/attention, lieact_attention): host preset only,
# when OpenCV is found. Data from the Debian packages' installed paths (opencv-doc, opencv-data).
# NO_SANITIZE: the suites decode video through OpenCV/FFmpeg (uninstrumented) and cost several
# times more under ASan; the input handling they test is the tool's, run here at -O2.
if(TARGET lieact_host_vision AND TARGET lieact_attention)
  set(_vision_defs
    LIEACT_OPENCV_DATA="${LIEACT_OPENCV_DATA}"
    LIEACT_OPENCV_CASCADES="${LIEACT_OPENCV_CASCADES}"
    LIEACT_VISP_IMAGES="${LIEACT_VISP_IMAGES}"
    LIEACT_ATTENTION_TOOL="$<TARGET_FILE:lieact_attention>")
  lieact_add_suite(test_perception HOST_ONLY NO_SANITIZE SOURCES perception.cpp LIBS lieact::host_vision TIMEOUT 120)
  lieact_add_suite(test_attention HOST_ONLY NO_SANITIZE SOURCES attention.cpp LIBS lieact::host_vision TIMEOUT 120)
  lieact_add_suite(test_workspace HOST_ONLY NO_SANITIZE SOURCES workspace.cpp LIBS lieact::host_vision TIMEOUT 120)
  foreach(_t test_perception test_attention test_workspace)
    if(TARGET ${_t})
      target_compile_definitions(${_t} PRIVATE ${_vision_defs})
      add_dependencies(${_t} lieact_attention)
    endif()
  endforeach()
endif()
