# auv-sim: the offline simulator (core + io + the run recording; no DDS runtime).
add_library(auv_sim_lib STATIC offline_run.cpp sweep.cpp)
target_include_directories(auv_sim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(auv_sim_lib PUBLIC auv_io auv_run_recording Threads::Threads PRIVATE auv_warnings)

add_executable(auv-sim main.cpp)
target_link_libraries(auv-sim PRIVATE auv_sim_lib CLI11::CLI11 spdlog::spdlog auv_warnings)
set_target_properties(auv-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS auv-sim RUNTIME DESTINATION bin)
