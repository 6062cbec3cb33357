# auv-faults: the fault injector. The timeline building (no DDS) and the DDS service are a library so
# tests can use them without the executable.
add_library(auv_faults STATIC timeline.cpp fault_service.cpp)
target_include_directories(auv_faults PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auv_faults PUBLIC auv_dds auv_io auv_node spdlog::spdlog PRIVATE auv_warnings)

add_executable(auv-faults main.cpp)
target_link_libraries(auv-faults PRIVATE auv_faults auv_dds auv_io auv_node CLI11::CLI11 spdlog::spdlog auv_warnings)
set_target_properties(auv-faults PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS auv-faults RUNTIME DESTINATION bin)
