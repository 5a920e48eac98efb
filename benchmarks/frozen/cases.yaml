# Frozen regression cases for `vogen bench regress` (see benchmarks/regress.py).
# Each case is rendered and compared file by file with benchmarks/frozen/<name>/.
# `ci-town` is small and runs in the test suite; the others run as a benchmark.
cases:
  - name: ci-town
    preset: town
    seed: 0
    frames: 3
    width: 310
    height: 94
  - name: suburb-s7
    preset: suburb
    seed: 7
    frames: 5
    width: 310
    height: 94
  - name: highway-s3
    preset: highway
    seed: 3
    frames: 5
    width: 310
    height: 94
