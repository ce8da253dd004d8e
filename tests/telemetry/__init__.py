"""Telemetry: the recordings the sidecar makes, its robustness, its imports, the native and web viewers."""
