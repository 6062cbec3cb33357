# auv-controller refuses a bad stack.realtime before any DDS call: exit 2, one line naming the
# file, the key and the reason (ctest controller_realtime_cli, label controller, under a second).
#   cmake -DBIN_DIR=<dir of the executables> -DWORK_DIR=<scratch dir> -P test_realtime_cli.cmake
if(NOT BIN_DIR OR NOT WORK_DIR)
  message(FATAL_ERROR "usage: cmake -DBIN_DIR=... -DWORK_DIR=... -P test_realtime_cli.cmake")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(failures 0)

# refused(NAME YAML KEY REASON): a scenario holding YAML exits 2 with one line naming KEY and REASON.
function(refused name yaml key reason)
  set(file "${WORK_DIR}/${name}.yaml")
  file(WRITE "${file}" "${yaml}")
  execute_process(COMMAND "${BIN_DIR}/auv-controller" --scenario "${file}" --domain 0
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out TIMEOUT 20)
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines lines)
  if(rc STREQUAL "2" AND lines EQUAL 1 AND err MATCHES "${name}.yaml: ${key}: ${reason}")
    string(STRIP "${err}" line)
    message(STATUS "ok: ${name} -> 2: ${line}")
  else()
    message(SEND_ERROR "FAILED: ${name}: exit ${rc} (want 2), ${lines} stderr lines (want 1 naming ${key}):\n${err}")
    math(EXPR failures "${failures} + 1")
    set(failures ${failures} PARENT_SCOPE)
  endif()
endfunction()

refused(fifo_without_priority "stack:\n  realtime:\n    policy: fifo\n" "stack.realtime.priority" "must be 1..99 with policy fifo")
refused(priority_with_other "stack:\n  realtime:\n    priority: 50\n" "stack.realtime.priority" "must be 0 with policy other")
refused(unknown_policy "stack:\n  realtime:\n    policy: deadline\n" "stack.realtime.policy" "unknown")
refused(cpu_below "stack:\n  realtime:\n    cpu: -3\n" "stack.realtime.cpu" "")
refused(priority_above "stack:\n  realtime:\n    policy: fifo\n    priority: 120\n" "stack.realtime.priority" "")

if(failures GREATER 0)
  message(FATAL_ERROR "${failures} case(s) failed")
endif()
