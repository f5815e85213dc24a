"""The bench's cases, shipped with the package so that `pantoexu bench` runs from any
install: copies of cases/curve_insertion/straight.toml and r4000.toml (the test suite
checks that they are the same files)."""
from pathlib import Path

BENCH_CASES = Path(__file__).resolve().parent
