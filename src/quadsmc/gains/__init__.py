"""The tuned gains of every controller per vehicle (VEHICLE.toml), written by scripts/tune_all.py
with one budget for all; `quadsmc compare --gains tuned` flies them (quadsmc.compare.gains)."""
