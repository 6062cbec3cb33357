# The realtime plant's schedule on a fake clock (label plant: no DDS traffic, no process).
add_executable(plant_tests test_main.cpp test_realtime_schedule.cpp)
target_link_libraries(plant_tests PRIVATE auv_plant_schedule Catch2::Catch2 auv_warnings)
auv_catch_discover_tests(plant_tests PROPERTIES LABELS plant)
