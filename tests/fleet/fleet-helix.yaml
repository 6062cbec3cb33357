# Fleet test, vehicle 1: the healthy helix, short.
scenario: fleet-helix
duration_s: 10
