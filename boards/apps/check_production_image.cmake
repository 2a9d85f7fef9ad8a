# Checks a production image after linking and prints its size against its budget:
#   cmake -DNM=<nm> -DSIZE=<size> -DIMAGE=<elf> -DFLASH_BUDGET=<bytes> -DRAM_BUDGET=<bytes>
#         -DSTACK_MEASURED=<bytes> -DSTACK_MEASURED_BY=<test> [-DFLASH_CEILING=<bytes> -DRAM_CEILING=<bytes>]
#         -P check_production_image.cmake
# (the stack's high-water mark is a run's figure, stated here as measured, with the run)
# Fails when a simulator (lieact::hal::Sim*) or the test scenario code (lieact::app::ControllerNode,
# LimitMonitor, and their fixed-point twins FixedControllerNode, FixedLimitMonitor) is linked in. Flash = .vectors + .text + .ARM.exidx + .data (its load image);
# static RAM = .data + .bss; the stack is the linker's reserve (.stack). Fails too when the
# flash or the static RAM is above its ceiling (the last measured size and a margin: growth
# does not pass unnoticed on the way to the budget).
execute_process(COMMAND ${NM} -C ${IMAGE} OUTPUT_VARIABLE _syms RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "production image: nm failed on ${IMAGE}")
endif()
string(REGEX MATCHALL "[^\n]*(lieact::hal::Sim|lieact::app::(Fixed)?ControllerNode|lieact::app::(Fixed)?LimitMonitor)[^\n]*" _bad "${_syms}")
if(_bad)
  list(GET _bad 0 _first)
  message(FATAL_ERROR "production image ${IMAGE}: simulator or test code linked in: ${_first}")
endif()
execute_process(COMMAND ${SIZE} -A ${IMAGE} OUTPUT_VARIABLE _sections)
set(_flash 0)
set(_ram 0)
set(_stack 0)
foreach(_sec vectors text ARM.exidx ARM.extab data bss stack)
  string(REPLACE "." "\\." _re "${_sec}")
  if(_sections MATCHES "\n\\.${_re} +([0-9]+)")
    set(_n ${CMAKE_MATCH_1})
    if(_sec STREQUAL "bss")
      math(EXPR _ram "${_ram} + ${_n}")
    elseif(_sec STREQUAL "stack")
      set(_stack ${_n})
    elseif(_sec STREQUAL "data")
      math(EXPR _ram "${_ram} + ${_n}")
      math(EXPR _flash "${_flash} + ${_n}")
    else()
      math(EXPR _flash "${_flash} + ${_n}")
    endif()
  endif()
endforeach()
math(EXPR _total "${_ram} + ${_stack}")
get_filename_component(_name ${IMAGE} NAME)
message("production image ${_name}: flash ${_flash} B (goal ${FLASH_BUDGET}), static RAM ${_ram} B + stack ${_stack} B = ${_total} B (goal ${RAM_BUDGET}); stack high-water ${STACK_MEASURED} B measured by ${STACK_MEASURED_BY}; no simulator, no test code")
if(DEFINED FLASH_CEILING AND _flash GREATER FLASH_CEILING)
  message(FATAL_ERROR "production image ${_name}: flash ${_flash} B above its ceiling ${FLASH_CEILING} B (boards/apps/CMakeLists.txt; what grew it: arm-none-eabi-nm --size-sort -S)")
endif()
if(DEFINED RAM_CEILING AND _ram GREATER RAM_CEILING)
  message(FATAL_ERROR "production image ${_name}: static RAM ${_ram} B above its ceiling ${RAM_CEILING} B (boards/apps/CMakeLists.txt)")
endif()
