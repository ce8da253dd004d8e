"""The code that runs where the runs execute (worker processes, Dask workers): the fmpy
master (`cosim`), the execution layer (`pool`), the study's task (`study`).

A Dask worker imports this package from the zip the client uploads (`pool.Pool`), so it needs
only the software environment. Keep this file free of imports and state: Dask reloads it
when the zip arrives, also in the client's process when the scheduler runs there.
"""
