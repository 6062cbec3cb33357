# auv-report tests (label: report). The driver is Python (unittest), run with Debian's Python 3
# (AUV_REPORT_PYTHON, default /usr/bin/python3), against the generated wrapper bin/auv-report.
# With the auv-sim target the run folder is a real 25 s fault1 run, otherwise synthetic.
if(NOT DEFINED AUV_REPORT_PYTHON)
  set(AUV_REPORT_PYTHON /usr/bin/python3)
endif()
set(_report_driver ${CMAKE_CURRENT_SOURCE_DIR}/test_report.py)
set(_report_args --auv-report ${CMAKE_BINARY_DIR}/bin/auv-report
                 --workdir ${CMAKE_CURRENT_BINARY_DIR}/work)
if(TARGET auv-sim)
  list(APPEND _report_args --sim $<TARGET_FILE:auv-sim>)
endif()

add_test(NAME report_from_short_run
         COMMAND ${AUV_REPORT_PYTHON} -B ${_report_driver} ${_report_args}
                 ReportFromShortRun SeveralRuns)
add_test(NAME report_errors
         COMMAND ${AUV_REPORT_PYTHON} -B ${_report_driver} ${_report_args} Errors)
# auv-report --sweep: a real small auv-sim sweep (skipped without the auv-sim target) and synthetic ones.
add_test(NAME report_sweep
         COMMAND ${AUV_REPORT_PYTHON} -B ${_report_driver} ${_report_args} SweepReport)
set_tests_properties(report_from_short_run report_errors report_sweep PROPERTIES
                     LABELS report TIMEOUT 300 ENVIRONMENT "MPLBACKEND=Agg")
