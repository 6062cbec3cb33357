# auv_node: what every process shares (signals, clocks, logging, common CLI). No DDS.
add_library(auv_node STATIC src/runtime.cpp src/realtime.cpp)
target_include_directories(auv_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auv_node PUBLIC auv_io spdlog::spdlog CLI11::CLI11 PRIVATE auv_warnings)
# The one DDS configuration of the stack: processes and tools use it when CYCLONEDDS_URI is unset.
target_compile_definitions(auv_node PRIVATE AUV_DEFAULT_DDS_CONFIG="${PROJECT_SOURCE_DIR}/deploy/cyclonedds-loopback.xml")
