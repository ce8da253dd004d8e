"""The project's Python tests, one package grouped by concern: fmi/ (the FMI 2.0 interface: XML,
state machines, FMU states, bad input), fmi3/ (the FMI 3.0 archives), physics/ (against
Pinocchio, roboticstoolbox-python and scipy), masters/ (fmpy, libcosim, the Rust master),
study/, campaign/, telemetry/ (the sidecar, the viewers), platforms/ (win64, FMI 2.0 and 3.0),
reference/ (the reference data's generators) and support/ (the helper masters). Run from the
checkout's root: `python -m pytest tests`."""
