"""How a world becomes a dataset: simulation, rendering, weather, writing, the CLI."""
__version__ = "0.1.0"
