# auv_plant_schedule: the realtime plant's schedule without I/O (step grid, wake-ups, failsafe);
# no DDS, unit-tested with a fake clock in tests/plant.
add_library(auv_plant_schedule STATIC realtime_schedule.cpp)
target_include_directories(auv_plant_schedule PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auv_plant_schedule PRIVATE auv_warnings)

# auv-plant: the plant emulator (core's true plant behind the DDS topics).
add_executable(auv-plant main.cpp plant_node.cpp)
target_link_libraries(auv-plant PRIVATE auv_plant_schedule auv_dds auv_io auv_node CLI11::CLI11 spdlog::spdlog
                                        auv_warnings)
set_target_properties(auv-plant PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS auv-plant RUNTIME DESTINATION bin)
