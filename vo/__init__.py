"""What uses a dataset: KITTI I/O, evaluation (and later DeepVO, inpainting, plots).

Nothing here imports the renderer.
"""
