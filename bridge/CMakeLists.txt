# auv_bridge_core: what the hardware bridge speaks and how it scales thrust, without DDS (its one I/O is the serial link):
# the MAVLink 2 codec (frames, CRC_EXTRA, streaming parser, sequence tracking) and the
# thruster-level pieces built on the calibration (core thruster_curve, io calibration loader).
# The thruster board: its framed protocol (board_protocol, no I/O), the device speaking it over
# any ByteLink (board_device) and the termios serial link (serial_link, the one part doing I/O).
add_library(auv_bridge_core STATIC src/mavlink.cpp src/board_protocol.cpp src/board_device.cpp src/serial_link.cpp)
add_library(auv::bridge_core ALIAS auv_bridge_core)
target_include_directories(auv_bridge_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auv_bridge_core PUBLIC auv_core auv_io PRIVATE auv_warnings)
