# The controller's loop on a fake clock (label controller: no DDS traffic, no process), and the
# restarted-plant case across processes (label stack).
add_executable(controller_tests test_main.cpp test_control_loop.cpp)
target_link_libraries(controller_tests PRIVATE auv_control_loop auv_dds Catch2::Catch2 auv_warnings)
catch_discover_tests(controller_tests PROPERTIES LABELS controller)
