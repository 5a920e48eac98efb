# The robustness grid of `vogen bench robustness` (see benchmarks/robustness.py).
# Test sequences use seeds that no training set uses (training seeds are < 1000 by convention).
# 416x128 is the resolution the CPU DeepVO checkpoints were trained at (benchmarks/bench_deepvo.py);
# clean streets (traffic 0, parked cars stay) so that traffic is a condition of its own.
render: {width: 416, height: 128, stereo: false, traffic: 0}
sequences:
  - {preset: town, seed: 1001, frames: 200}
conditions:
  - {name: clean}
  - {name: rain-25, weather: rain, density: 25}
  - {name: rain-50, weather: rain, density: 50}
  - {name: rain-75, weather: rain, density: 75}
  - {name: fog-25, weather: fog, density: 25}
  - {name: fog-50, weather: fog, density: 50}
  - {name: fog-75, weather: fog, density: 75}
  - {name: traffic, traffic: 60}
  - {name: night-25, weather: night, density: 25}
  - {name: night-50, weather: night, density: 50}
  - {name: night-75, weather: night, density: 75}
  - {name: blur-25, weather: motion-blur, density: 25}
  - {name: blur-50, weather: motion-blur, density: 50}
  - {name: blur-75, weather: motion-blur, density: 75}
  - {name: vibration-25, road_roughness: 25}
  - {name: vibration-50, road_roughness: 50}
  - {name: vibration-75, road_roughness: 75}
# A system is any command that writes a KITTI pose file. Placeholders: {vogen} (this vogen),
# {data} (dataset root), {sequence} (NN), {out} (pose file to write), {images} (image folder).
systems:
  - name: classic
    command: "{vogen} vo-classic --data {data} --sequence {sequence} --out {out}"
  - name: deepvo
    command: "{vogen} predict --ckpt runs/deepvo/best.pt --data {data} --sequence {sequence} --out {out}"
    requires: [runs/deepvo/best.pt]
  - name: robust-deepvo
    command: "{vogen} predict --ckpt runs/robust-deepvo/best.pt --data {data} --sequence {sequence} --images {images} --out {out}"
    images: inpainted_2
    inpaint: reproject+telea   # what `vogen bench train-robust` trains on; reproject+ffc needs inpaint_args: "--ckpt runs/ffc/best.pt"
    requires: [runs/robust-deepvo/best.pt]
