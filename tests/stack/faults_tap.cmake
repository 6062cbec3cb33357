# auv-faults + auv-tap (+ a waiting auv-plant) end to end over DDS (included from tests/stack/CMakeLists.txt).
# Domain 201 is this test's own: no other test may use it, so runs in parallel never see each other's data.
if(TARGET auv-faults AND TARGET auv-tap AND TARGET auv-plant)
  add_test(NAME stack_faults_cli
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/test_faults_cli.sh $<TARGET_FILE_DIR:auv-faults> ${PROJECT_SOURCE_DIR} 201)
  set_tests_properties(stack_faults_cli PROPERTIES LABELS "stack;dds" TIMEOUT 120)
endif()
