"""Physically based weather over clean renders (fog, rain, night, motion blur), in linear light.

Pure functions of (clean sRGB image, decoded depth, K, poses, exposure, seeded randomness, parameters);
`SequenceWeather` applies a parsed `--weather` to the frames of one sequence and reports the resolved
physical parameters for vogen.yaml. The same code serves `vogen render --weather` and `vogen weather`.
"""
from generator.weather.spec import KINDS, WeatherSpec, parse_weather  # noqa: F401
