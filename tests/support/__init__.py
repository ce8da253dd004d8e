"""What the tests share: the build (`build`), a ctypes FMI 2.0 master (`fmi_raw`), the state
machine harness of co-simulation (`fmi_states`), our C master (`fmi_master`, fmi_master.c,
win64/), the leak test's C program (fmu_cycles.c) and the sidecar's helpers (`telemetry`)."""
