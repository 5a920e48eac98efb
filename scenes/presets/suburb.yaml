# vogen scene preset "suburb": a winding loop road with side streets, houses, lawns and trees.
base: town
layout: curved
curved:
  radius_m: 185.0
  wobble: 0.24
  side_streets: 7
road:
  lanes_per_direction: 1
  lane_width_m: 3.3
  parking_lane_m: 2.2
  sidewalk_width_m: 2.2
  corner_radius_m: 5.0
  speed_limit_mps: 11.1
markings:
  centre_line: dashed
  stop_lines: true
  crosswalks: false
buildings:
  style: house
  frontage_fill: 0.85
  min_height_m: 5.5
  max_height_m: 9.0
  min_width_m: 9.0
  max_width_m: 15.0
  min_depth_m: 8.0
  max_depth_m: 12.0
  setback_m: 6.0
  storefront_share: 0.0
trees:
  spacing_m: 9.0
  probability: 0.75
  min_height_m: 6.0
  max_height_m: 13.0
street_lights:
  spacing_m: 40.0
parked_cars:
  density: 0.3
ground:
  far_ring: false
  hills: 26
sky_color: [160, 192, 228]
traffic:
  default: 25               # --traffic when not given
