# auv-tap echo with no writer: exit 3 after --timeout, with one message naming the topic and the domain.
# -DTAP=<auv-tap> -DCONFIG=<cyclonedds xml>
set(ENV{CYCLONEDDS_URI} "file://${CONFIG}")
execute_process(COMMAND ${TAP} echo controller_status --timeout 1 --domain 225
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 30)
if(NOT rc EQUAL 3)
  message(FATAL_ERROR "expected exit 3, got '${rc}'\nstdout: ${out}\nstderr: ${err}")
endif()
if(NOT err MATCHES "no sample on auv_ControllerStatus in domain 225 within 1 s")
  message(FATAL_ERROR "message does not name the topic and the domain:\n${err}")
endif()
if(NOT out STREQUAL "")
  message(FATAL_ERROR "printed data although nothing was published:\n${out}")
endif()
