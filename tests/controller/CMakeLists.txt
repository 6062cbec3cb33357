# The controller's loop on a fake clock (label controller: no DDS traffic, no process), and the
# restarted-plant case across processes (label stack).
add_executable(controller_tests test_main.cpp test_control_loop.cpp test_realtime.cpp)
target_link_libraries(controller_tests PRIVATE auv_control_loop auv_dds Catch2::Catch2 auv_warnings)
auv_catch_discover_tests(controller_tests PROPERTIES LABELS controller)

# A realtime controller and a plant that is killed (-9) and started again (DDS domain 218).
add_test(NAME controller_plant_restart
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plant_restart_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 218
                 ${CMAKE_CURRENT_BINARY_DIR}/work_plant_restart)
set_tests_properties(controller_plant_restart PROPERTIES LABELS stack TIMEOUT 180 RUN_SERIAL TRUE)

# A bad stack.realtime exits 2 with file, key and reason, before any DDS call (under a second).
add_test(NAME controller_realtime_cli
         COMMAND ${CMAKE_COMMAND} -DBIN_DIR=${CMAKE_BINARY_DIR}/bin -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/realtime_cli_work
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/test_realtime_cli.cmake)
set_tests_properties(controller_realtime_cli PROPERTIES LABELS controller TIMEOUT 60)

# A realtime controller and plant at SCHED_FIFO 80: their threads and DDS receive threads as asked, the loop
# answering (DDS domain 218, shared with controller_plant_restart: both run alone).
add_test(NAME controller_realtime_fifo
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/realtime_fifo_test.sh ${CMAKE_BINARY_DIR}/bin 218
                 ${CMAKE_CURRENT_BINARY_DIR}/work_realtime_fifo)
set_tests_properties(controller_realtime_fifo PROPERTIES LABELS stack TIMEOUT 120 RUN_SERIAL TRUE)
