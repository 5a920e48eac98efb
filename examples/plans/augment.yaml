# A training-augmentation set: 2 presets x 10 seeds x (clean + fog 25/50/75 + rain 25/50/75) = 140 sequences.
presets: [town, suburb]
seeds: {from: 100, to: 109}            # inclusive
frames: 200
weather:
  - {kind: clear}
  - {kind: fog, density: [25, 50, 75]}
  - {kind: rain, density: [25, 50, 75]}
# traffic: [0, 60]                     # once the renderer has --traffic
width: 1241
height: 376
preview: false
first_sequence: 0
split: {val: 0.1, test: 0.1}           # fractions of the seeds (or lists of seeds); the rest is train
retries: 2
resources: {num_cpus: 1, memory_gb: 2} # Ray hints per job
