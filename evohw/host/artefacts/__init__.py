"""Evolved circuits as artefacts: standalone Verilog proven equivalent, their size, and how
they fail (docs/artefacts.md)."""
