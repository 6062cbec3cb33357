# auv_bridge_core: what the hardware bridge speaks and how it scales thrust, without DDS or I/O:
# the MAVLink 2 codec (frames, CRC_EXTRA, streaming parser, sequence tracking) and the
# thruster-level pieces built on the calibration (core thruster_curve, io calibration loader).
add_library(auv_bridge_core STATIC src/mavlink.cpp src/lifecycle.cpp src/mock_device.cpp)
add_library(auv::bridge_core ALIAS auv_bridge_core)
target_include_directories(auv_bridge_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auv_bridge_core PUBLIC auv_core auv_io PRIVATE auv_warnings)

# auv_bridge_config: the bridge's configuration file and the device factory (the one place that
# knows every protocol). Reads files, so not in the I/O-free core.
add_library(auv_bridge_config STATIC src/bridge_config.cpp src/device_factory.cpp)
target_link_libraries(auv_bridge_config PUBLIC auv_bridge_core auv_io PRIVATE auv_warnings)
