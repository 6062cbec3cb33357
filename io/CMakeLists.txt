# auv_io: YAML configuration (load, validate, write) and the run folder (CSV, JSON). No DDS.
add_library(auv_io STATIC src/calibration.cpp src/config.cpp src/json.cpp src/run_folder.cpp)
add_library(auv::io ALIAS auv_io)
target_include_directories(auv_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auv_io PUBLIC auv_core yaml-cpp spdlog::spdlog CLI11::CLI11 PRIVATE auv_warnings)
target_compile_definitions(auv_io PRIVATE AUV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
