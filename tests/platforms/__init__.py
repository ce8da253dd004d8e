"""Platforms: the win64 binaries (FMI 2.0 and FMI 3.0 archives) under Wine against linux64."""
