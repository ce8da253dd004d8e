"""The fault-tolerance campaign: files, searches, resumption, Monte Carlo, the fmpy check, the run metrics."""
