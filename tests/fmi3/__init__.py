"""The FMI 3.0 archives (target/fmu/fmi3/): through independent importers against the FMI 2.0
archives built from the same model code, and their state machines against the standard's tables."""
