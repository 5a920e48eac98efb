# `vogen bench train-robust` (benchmarks/train_robust.py): the Robust DeepVO that the robustness grid
# (benchmarks/robustness.yaml, system robust-deepvo) evaluates.
#
# 1. plan     a `vogen batch` plan (written to RUN_DIR/plan.yaml): weather variants of each clean training
#             render, composited with the weather pass (not re-rendered). Training seeds are < 1000 (the
#             grid's test seeds are >= 1000). 4 seeds x 7 variants = 28 sequences of 120 frames at 416x128
#             (the resolution of the DeepVO baseline of benchmarks/bench_deepvo.py); seed 7 is validation.
# 2. inpaint  `vogen inpaint --method reproject+telea` on every sequence: the network trains on the
#             inpainted weather variants (inpainted_2 = weather over the full frame, then the dynamic actors
#             removed), the same images the grid feeds it.
# 3. train    `vogen train --images inpainted_2` with the CPU recipe of the DeepVO baseline
#             (64x192 input, LSTM 256, channels x0.25, Adam 1e-3, h-flip), for a CPU-time budget.
# Default cost on the 2-core shared machine (measured): 142 s batch, 157 s inpainting, 8 CPU-min training
# = 2 epochs in 887 s wall (load ~6); 19.8 min in all.
plan:
  presets: [town]
  seeds: [1, 2, 3, 7]
  frames: 120
  traffic: [40]
  weather:
    - {kind: clear}
    - {kind: fog, density: [35, 70]}
    - {kind: rain, density: [35, 70]}
    - {kind: night, density: [60]}
    - {kind: motion-blur, density: [60]}
  width: 416
  height: 128
  stereo: false
  preview: false
  split: {val: [7], test: []}
inpaint: {method: reproject+telea}
train:
  img-size: 64x192
  hidden: 256
  channels-scale: 0.25
  optimizer: adam
  lr: 0.001
  weight-decay: 0.000005
  batch-size: 4
  seq-len: "5,7"
  hflip: true
  epochs: 20
  time-budget: 8          # minutes of ...
  budget-clock: cpu       # ... this process's CPU time (reproducible budget on a shared machine)
  seed: 0
  threads: 2
