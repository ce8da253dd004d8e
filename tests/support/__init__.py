"""What the tests share: the build (`build`), ctypes FMI 2.0 and FMI 3.0 masters (`fmi_raw`,
`fmi3_raw`), the state machine harness of co-simulation (`fmi_states`), our C master of both
standards (`fmi_master`, fmi_master.c, win64/), the C CVODE model-exchange master
(cvode_me_master.c), the leak test's C program (fmu_cycles.c), Table 1 (`table1`) and the
sidecar's helpers (`telemetry`)."""
