# vogen scene preset "highway": a long, gently curving dual carriageway; fast, few buildings.
base: town
layout: highway
highway:
  length_m: 3200.0
  min_curve_radius_m: 700.0
road:
  lanes_per_direction: 2
  lane_width_m: 3.75
  parking_lane_m: 0.0
  median_m: 4.0
  shoulder_m: 2.8
  sidewalk_width_m: 0.0
  curb_height_m: 0.15
  speed_limit_mps: 27.8
markings:
  centre_line: none
  lane_lines: dashed
  edge_lines: true
  stop_lines: false
  crosswalks: false
buildings:
  style: industrial
  frontage_fill: 0.12
  min_height_m: 8.0
  max_height_m: 16.0
  min_width_m: 30.0
  max_width_m: 70.0
  min_depth_m: 20.0
  max_depth_m: 45.0
  setback_m: 45.0
  storefront_share: 0.0
trees:
  spacing_m: 7.0
  probability: 0.85
  min_height_m: 8.0
  max_height_m: 16.0
  roadside_belt: true
street_lights:
  spacing_m: 60.0
signs:
  probability: 1.0
parked_cars:
  density: 0.0
ground:
  far_ring: false
  hills: 40
sky_color: [158, 190, 226]
sun:
  elevation_deg: 40.0
traffic:
  default: 30               # --traffic when not given
