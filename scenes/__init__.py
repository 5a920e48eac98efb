"""What the world is: procedural roads, buildings, textures and presets. No rendering here.

- `scenes.world`: the contract (World, MeshGroup, RoadGraph, Route, Actor, Cityscapes trainIds).
- `scenes.rng`: independent random streams per concern.
- `scenes.presets`: `load_preset(name_or_path)`, `list_presets()`, `PresetError` (YAML in presets/).
- `scenes.build`: `build_world(preset, seed, min_route_length_m=1000.0) -> World`.
- `scenes.layouts` (grid / curved / highway road networks and routes), `scenes.objects` (buildings,
  trees, cars, poles, signs), `scenes.textures` (procedural textures), `scenes.mesh` (geometry
  accumulation and baked lighting), `scenes.validate` (route checks used by the tests).

Importing `scenes` is light: numpy, OpenCV, scipy and PyYAML only, never pyrender or OpenGL.
"""
