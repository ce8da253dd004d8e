"""pumaftc: the Python side of the PUMA 560 fault-tolerant control study, over the two FMUs
(PumaPlant.fmu, PumaController.fmu) built in this checkout.

    from pumaftc import campaign, study
    result = campaign.run("examples/campaigns/envelope.toml", workers=2)
    result.cells.to_pylist()           # one row per cell (a pyarrow Table)
    result = study.run(["examples/scenarios/05_fault_cases.toml"])
    result.table()                     # one row per run (a pyarrow Table)

- `pumaftc.masters`: the masters: `cosim` (both FMUs connected through fmpy), `libcosim` (the
  .ssp in libcosim), `model_exchange` (scipy between the controller's time events), `rust`
  (the Rust master `puma-cosim`: batches of runs and the run metrics of `puma::metrics`);
- `pumaftc.study`: the paper study (scenario files, tasks, report);
- `pumaftc.campaign`: the fault-tolerance campaign (campaign files, searches, dataset, report);
- `pumaftc.pool`: where runs execute (local processes or a Dask cluster);
- `pumaftc.sidecar`, `pumaftc.ssp`, `pumaftc.paths`: the Rerun sidecar, the .ssp, where the
  checkout's builds are.

Command lines: `puma-study`, `puma-campaign`, `puma-fmpy`, `puma-libcosim`, `puma-me` (or
`python -m pumaftc.study`, `pumaftc.campaign`, `pumaftc.masters.cosim`, …).

A Dask worker gets this package from the zip the client uploads (`pool.Pool`), so it needs
only the software environment. Keep this file free of imports and state: Dask reloads it when
the zip arrives, also in the client's process when the scheduler runs there.
"""
