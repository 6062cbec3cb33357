# The paper's experiment (spec §4) with healthy thrusters. Every key not given here takes the
# paper's value (Table 1 gains, ODIN's nominal model, the [project] true plant of spec §1).
scenario: healthy
duration_s: 150
faults: []
