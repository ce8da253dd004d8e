"""The FMI 2.0 interface of both FMUs: the XML against the binaries, the state machines of co-simulation
and model exchange, FMU states, directional derivatives, logging and bad input."""
