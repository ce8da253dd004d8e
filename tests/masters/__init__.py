"""The masters agree: fmpy, the Rust master, the native loop and libcosim (from the .ssp)."""
