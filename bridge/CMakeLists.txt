# auv_bridge_core: what the hardware bridge speaks and how it scales thrust, without DDS (I/O only in the links):
# the MAVLink 2 codec (frames, CRC_EXTRA, streaming parser, sequence tracking), the thruster board's
# framed protocol (board_protocol, no I/O), and the devices (mavlink_device, board_device) and links
# (udp_link, serial_link: the parts doing I/O) behind the one ThrusterDevice interface (device.hpp).
add_library(auv_bridge_core STATIC src/mavlink.cpp src/udp_link.cpp src/mavlink_device.cpp src/board_protocol.cpp
                                   src/board_device.cpp src/serial_link.cpp)
add_library(auv::bridge_core ALIAS auv_bridge_core)
target_include_directories(auv_bridge_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auv_bridge_core PUBLIC auv_core auv_io PRIVATE auv_warnings)
