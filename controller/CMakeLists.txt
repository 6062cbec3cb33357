# auv-controller: APISM-FTC behind the DDS topics.
add_executable(auv-controller main.cpp controller_node.cpp)
target_link_libraries(auv-controller PRIVATE auv_dds auv_io auv_node CLI11::CLI11 spdlog::spdlog auv_warnings)
set_target_properties(auv-controller PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS auv-controller RUNTIME DESTINATION bin)
