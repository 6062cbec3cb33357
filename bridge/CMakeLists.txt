# auv_bridge_core: what the hardware bridge speaks and how it scales thrust, without DDS (I/O only in the links):
# the MAVLink 2 codec (frames, CRC_EXTRA, streaming parser, sequence tracking), the thruster board's
# framed protocol (board_protocol, no I/O), the bridge's lifecycle, and the devices (mavlink_device,
# board_device, mock_device) and links
# (udp_link, serial_link: the parts doing I/O) behind the one ThrusterDevice interface (device.hpp).
add_library(auv_bridge_core STATIC src/mavlink.cpp src/udp_link.cpp src/mavlink_device.cpp src/board_protocol.cpp
                                   src/board_device.cpp src/serial_link.cpp src/lifecycle.cpp src/mock_device.cpp)
add_library(auv::bridge_core ALIAS auv_bridge_core)
target_include_directories(auv_bridge_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auv_bridge_core PUBLIC auv_core auv_io PRIVATE auv_warnings)

# auv_bridge_config: the bridge's configuration file and the device factory (the one place that
# knows every protocol). Reads files, so not in the I/O-free core.
add_library(auv_bridge_config STATIC src/bridge_config.cpp src/device_factory.cpp)
target_link_libraries(auv_bridge_config PUBLIC auv_bridge_core auv_io PRIVATE auv_warnings)

# auv-bridge: the process in the plant's place (DDS), and its arm/disarm tool.
if(AUV_BUILD_DDS)
  add_executable(auv-bridge main.cpp bridge_node.cpp)
  target_link_libraries(auv-bridge PRIVATE auv_bridge_config auv_dds auv_io auv_node CLI11::CLI11 spdlog::spdlog
                                           auv_warnings)
  set_target_properties(auv-bridge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  install(TARGETS auv-bridge RUNTIME DESTINATION bin)
endif()
