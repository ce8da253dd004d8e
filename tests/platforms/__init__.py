"""Platforms: the win64 binaries under Wine against linux64."""
