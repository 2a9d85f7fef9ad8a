# lieact::hal_ipv4 — the controller images' own small IPv4 stack (ARP, IPv4 without fragments,
# ICMP echo, UDP) over any FrameDevice, and a DatagramSocket on it. Header-only,
# allocation-free, no globals: builds for the host (its tests and fuzz target), the Linux
# board and the Cortex-M boards (the production MXT images; docs/mxt.md).
add_library(lieact_hal_ipv4 INTERFACE)
add_library(lieact::hal_ipv4 ALIAS lieact_hal_ipv4)
target_include_directories(lieact_hal_ipv4 INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_hal_ipv4 INTERFACE lieact::hal)
