"""What the world is: procedural roads, buildings, textures and presets. No rendering here."""
