"""The paper study: its tables against an independent simulation, its runner (processes, Dask), the examples."""
