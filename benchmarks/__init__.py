"""Benchmarks: speed figures, frozen-seed regression and robustness grids (`vogen bench ...`)."""
