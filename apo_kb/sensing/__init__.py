"""Sensor simulation and feature fitting (groundwork for simulated execution)."""
