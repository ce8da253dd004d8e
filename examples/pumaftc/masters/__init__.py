"""The masters: the two FMUs connected and run by fmpy (`cosim`, co-simulation), libcosim
(`libcosim`, from the .ssp), a small model-exchange master (`model_exchange`: scipy between the
controller's time events) and the Rust master (`rust`: the `puma-cosim` binary, batches of
runs and the run metrics). Each module is also a command line (`puma-fmpy`, `puma-libcosim`,
`puma-me`)."""
