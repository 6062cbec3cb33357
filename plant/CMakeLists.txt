# auv-plant: the plant emulator (core's true plant behind the DDS topics).
add_executable(auv-plant main.cpp plant_node.cpp)
target_link_libraries(auv-plant PRIVATE auv_dds auv_io auv_node CLI11::CLI11 spdlog::spdlog auv_warnings)
set_target_properties(auv-plant PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS auv-plant RUNTIME DESTINATION bin)
