# The auv-sim command line (ctest test_auv_sim_cli, label io):
#   cmake -DAUV_SIM=<auv-sim> -DWORK_DIR=<scratch dir> -P test_auv_sim_cli.cmake
if(NOT AUV_SIM OR NOT WORK_DIR)
  message(FATAL_ERROR "usage: cmake -DAUV_SIM=... -DWORK_DIR=... -P test_auv_sim_cli.cmake")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(failures 0)
# check(MESSAGE CONDITION...): the condition is passed as separate arguments (an if() expression).
macro(check msg)
  if(${ARGN})
    message(STATUS "ok: ${msg}")
  else()
    message(SEND_ERROR "FAILED: ${msg}")
    math(EXPR failures "${failures} + 1")
  endif()
endmacro()

# 1. --help exits 0 and lists the subcommands.
execute_process(COMMAND "${AUV_SIM}" --help RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("--help exits 0 (got ${rc})" rc EQUAL 0)
string(FIND "${out}" "replay" pos)
check("--help mentions replay" NOT pos EQUAL -1)
execute_process(COMMAND "${AUV_SIM}" run --help RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
foreach(name healthy fault1 dead-pair fault1-lag dead-t1)
  string(FIND "${out}" "${name}" pos)
  check("run --help lists the scenario ${name} from the scenario directory" NOT pos EQUAL -1)
endforeach()

# 2. A bad configuration: exit 2, the key named on stderr, no run folder written.
file(WRITE "${WORK_DIR}/bad.yaml" "scenario: bad\ncontroller:\n  k9: [1, 1, 1, 3, 3, 3]\n")
execute_process(COMMAND "${AUV_SIM}" run --scenario "${WORK_DIR}/bad.yaml" --out "${WORK_DIR}/bad_run" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("a bad config exits with status 2 (got ${rc})" rc EQUAL 2)
string(FIND "${err}" "controller.k9" pos)
check("stderr names the bad key controller.k9 (stderr: '${err}', stdout: '${out}')" NOT pos EQUAL -1)
check("no run folder is written for a bad config" NOT EXISTS ${WORK_DIR}/bad_run)

# 2b. A bad command-line override is a configuration error too.
execute_process(COMMAND "${AUV_SIM}" run --scenario no_such_scenario --out "${WORK_DIR}/none" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("an unknown scenario exits with status 2 (got ${rc})" rc EQUAL 2)
check("no run folder for an unknown scenario" NOT EXISTS ${WORK_DIR}/none)

# 3. A short fault1 run writes the run folder.
execute_process(COMMAND "${AUV_SIM}" run --scenario fault1 --duration 25 --out "${WORK_DIR}/run" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("run --scenario fault1 --duration 25 exits 0 (got ${rc}: ${err})" rc EQUAL 0)
foreach(f config.yaml timeseries.csv metrics.json)
  check("the run folder holds ${f}" EXISTS ${WORK_DIR}/run/${f})
endforeach()
if(EXISTS "${WORK_DIR}/run/timeseries.csv")
  file(STRINGS "${WORK_DIR}/run/timeseries.csv" rows)
  list(LENGTH rows n)
  check("timeseries.csv has a header and 2501 rows for 25 s at 100 Hz (got ${n} lines)" n EQUAL 2502)
endif()
if(EXISTS "${WORK_DIR}/run/metrics.json")
  file(READ "${WORK_DIR}/run/metrics.json" json)
  string(JSON scen ERROR_VARIABLE jerr GET "${json}" scenario)
  check("metrics.json is valid JSON naming the scenario (${jerr})" scen STREQUAL fault1)
  string(JSON onset ERROR_VARIABLE jerr GET "${json}" fault_onset_s)
  check("metrics.json: fault_onset_s = 20 (got ${onset})" onset EQUAL 20)
  foreach(k settle_time_s hold_until_s recovery_time_s max_abs_eta_error_after_recovery
            max_abs_nu_error_after_recovery rms_position_error_m rms_attitude_error_rad saturation_fraction
            chatter_sign_changes_per_s beta_hat_end)
    string(JSON t ERROR_VARIABLE jerr TYPE "${json}" ${k})
    check("metrics.json has ${k}" NOT jerr)
  endforeach()
endif()
if(EXISTS "${WORK_DIR}/run/config.yaml")
  file(READ "${WORK_DIR}/run/config.yaml" cfg)
  string(FIND "${cfg}" "duration_s: 25" pos)
  check("config.yaml records the overridden duration" NOT pos EQUAL -1)
endif()

# 4. replay: a 0.5 s thrust table gives the header and 501 rows, one per plant step from t = 0.
file(WRITE "${WORK_DIR}/thrust.csv" "t,u1,u2,u3,u4,u5,u6,u7,u8\n0,0,0,0,0,10,10,10,10\n0.5,0,0,0,0,0,0,0,0\n")
execute_process(COMMAND "${AUV_SIM}" replay --thrust "${WORK_DIR}/thrust.csv" --out "${WORK_DIR}/replay.csv"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("replay exits 0 (got ${rc}: ${err})" rc EQUAL 0)
if(EXISTS "${WORK_DIR}/replay.csv")
  file(STRINGS "${WORK_DIR}/replay.csv" rows)
  list(LENGTH rows n)
  check("replay.csv has a header and 501 rows (got ${n} lines)" n EQUAL 502)
  list(GET rows 0 header)
  check("replay header (got '${header}')" header STREQUAL t,x,y,z,phi,theta,psi,u,v,w,p,q,r)
  list(GET rows 1 first)
  string(REPLACE "," ";" first "${first}")
  list(GET first 0 t0)
  check("the first replay row is t = 0 (got ${t0})" t0 EQUAL 0)
  list(GET rows 501 last)
  string(REPLACE "," ";" last "${last}")
  list(GET last 0 t1)
  check("the last replay row is t = 0.5 (got ${t1})" t1 STREQUAL 0.5)
else()
  check("replay.csv written" FALSE)
endif()


# 5. replay refuses bad input with exit 2, the file and the line (old code: 1e300 logged a
#    negative step count and exited 0).
file(WRITE "${WORK_DIR}/huge.csv" "t,u1,u2,u3,u4,u5,u6,u7,u8\n0,0,0,0,0,0,0,0,0\n1e300,0,0,0,0,0,0,0,0\n")
execute_process(COMMAND "${AUV_SIM}" replay --thrust "${WORK_DIR}/huge.csv" --out "${WORK_DIR}/huge_out.csv"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("replay of a 1e300 s table exits 2 (got ${rc})" rc EQUAL 2)
string(FIND "${err}" "huge.csv:3: time 1e+300 s is beyond the replay limit" pos)
check("stderr names the file, the line and the limit (stderr: '${err}')" NOT pos EQUAL -1)
check("nothing is written for a refused table" NOT EXISTS "${WORK_DIR}/huge_out.csv")

# 6. The README's replay line on a file its earlier lines make: a run folder's timeseries.csv.
execute_process(COMMAND "${AUV_SIM}" replay --thrust "${WORK_DIR}/run/timeseries.csv" --out "${WORK_DIR}/states.csv"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("replay --thrust RUN/timeseries.csv exits 0 (got ${rc}: ${err})" rc EQUAL 0)
if(EXISTS "${WORK_DIR}/states.csv")
  file(STRINGS "${WORK_DIR}/states.csv" rows)
  list(LENGTH rows n)
  check("states.csv has a header and 25001 rows for the 25 s run (got ${n} lines)" n EQUAL 25002)
endif()

# 7. A run that blows up (a 1e12 N disturbance) stops, exits 3 and reports no metrics as valid
#    (old code: exit 0, "settled 0.01 s, rms 0 m").
file(WRITE "${WORK_DIR}/blowup.yaml" "scenario: blowup\nplant:\n  disturbance:\n    amplitude: [1e12, 0, 0, 0, 0, 0]\n")
execute_process(COMMAND "${AUV_SIM}" run --scenario "${WORK_DIR}/blowup.yaml" --out "${WORK_DIR}/blowup" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("a run that blows up exits 3 (got ${rc})" rc EQUAL 3)
string(FIND "${err}" "run stopped: state not finite at t = 0.01 s" pos)
check("the log says why and when (stderr: '${err}')" NOT pos EQUAL -1)
if(EXISTS "${WORK_DIR}/blowup/metrics.json")
  file(READ "${WORK_DIR}/blowup/metrics.json" json)
  string(JSON valid ERROR_VARIABLE jerr GET "${json}" valid)
  check("metrics.json: valid is false (got '${valid}' ${jerr})" valid STREQUAL "OFF")
  string(JSON ft ERROR_VARIABLE jerr GET "${json}" failure time_s)
  check("metrics.json: failure.time_s = 0.01 (got '${ft}')" ft STREQUAL "0.01")
  foreach(k settle_time_s rms_position_error_m saturation_fraction beta_hat_end)
    string(JSON t ERROR_VARIABLE jerr TYPE "${json}" ${k})
    check("metrics.json: ${k} is null (got ${t})" t STREQUAL "NULL")
  endforeach()
else()
  check("metrics.json written for a run that blew up" FALSE)
endif()

# 8. A fault after the end of the run: recovery null, with the reason (old code: 0).
execute_process(COMMAND "${AUV_SIM}" run --scenario fault1 --duration 10 --out "${WORK_DIR}/late" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("a 10 s fault1 run exits 0 (got ${rc})" rc EQUAL 0)
if(EXISTS "${WORK_DIR}/late/metrics.json")
  file(READ "${WORK_DIR}/late/metrics.json" json)
  string(JSON t ERROR_VARIABLE jerr TYPE "${json}" recovery_time_s)
  check("recovery_time_s is null for a fault after the end (got ${t})" t STREQUAL "NULL")
  string(JSON note ERROR_VARIABLE jerr GET "${json}" recovery_note)
  check("recovery_note gives the reason (got '${note}')" note STREQUAL "fault at 20 s is after the end of the run (10 s)")
endif()

# 9. [project] --fdi --sensor-noise: metrics.json holds the motion estimator's figures; the stack refuses both.
execute_process(COMMAND "${AUV_SIM}" run --scenario fault1 --duration 30 --fdi --sensor-noise 1e-3 --no-recording
                        --out "${WORK_DIR}/fdi" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("run --fdi --sensor-noise 1e-3 exits 0 (got ${rc}: ${err})" rc EQUAL 0)
if(EXISTS "${WORK_DIR}/fdi/metrics.json")
  file(READ "${WORK_DIR}/fdi/metrics.json" json)
  string(JSON n ERROR_VARIABLE jerr LENGTH "${json}" fdi effectiveness_estimate)
  check("fdi.effectiveness_estimate has 8 numbers (got ${n}, ${jerr})" n EQUAL 8)
  string(JSON det ERROR_VARIABLE jerr GET "${json}" fdi detection_time_s)
  check("fdi.detection_time_s is under 0.5 s (got ${det}, ${jerr})" det LESS 0.5)
  string(JSON iso ERROR_VARIABLE jerr GET "${json}" fdi isolation_time_s)
  check("fdi.isolation_time_s is a number of seconds (got ${iso}, ${jerr})" iso GREATER 0)
  string(JSON e1 ERROR_VARIABLE jerr GET "${json}" fdi effectiveness_estimate 0)
  check("fdi finds T1 weak (0.83) from the motion (got ${e1})" e1 LESS 0.88)
  string(JSON e2 ERROR_VARIABLE jerr GET "${json}" fdi effectiveness_estimate 1)
  check("fdi finds T2 healthy from the motion (got ${e2})" e2 GREATER 0.95)
endif()
execute_process(COMMAND "${AUV_SIM}" run --scenario fault1 --duration 5 --out "${WORK_DIR}/nofdi" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(READ "${WORK_DIR}/nofdi/metrics.json" json)
string(JSON t ERROR_VARIABLE jerr TYPE "${json}" fdi)
check("without --fdi metrics.json has no fdi key (got '${t}')" jerr)
execute_process(COMMAND "${AUV_SIM}" check --scenario fault1 --fdi --active --sensor-noise 1e-3
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("check --fdi --active --sensor-noise is a valid configuration (the stack runs all three) (got ${rc})" rc EQUAL 0)

execute_process(COMMAND "${AUV_SIM}" run --scenario fault1 --duration 1 --lag-compensation 0.25 --out "${WORK_DIR}/lagc"
                        --quiet RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("run --lag-compensation 0.25 exits 0 (got ${rc}: ${err})" rc EQUAL 0)
file(READ "${WORK_DIR}/lagc/config.yaml" yaml)
string(REGEX MATCH "lag_s: 0.25" lag "${yaml}")
check("--lag-compensation writes thrusters.lag_s into config.yaml" lag)
string(REGEX MATCH "lag_compensation:[^\n]*\n[ ]*enabled: true" enabled "${yaml}")
check("--lag-compensation enables controller.lag_compensation in config.yaml" enabled)

if(failures GREATER 0)
  message(FATAL_ERROR "${failures} auv-sim CLI check(s) failed")
endif()
