vogen_version: 0.1.0
seed: 0
preset: town
sequence: '00'
fps: 10.0
camera: {width: 310, height: 94, fx: 179.56918614, fy: 179.714, cx: 151.675880741, cy: 46.303925, baseline_m: 0.54,
  height_m: 1.65, forward_m: 0.8}
gl: osmesa
stereo: true
scene:
  layout: grid
  blocks: {x: 5, y: 4, min_size_m: 62.0, max_size_m: 95.0, outer_m: 60.0}
  curved: {radius_m: 180.0, wobble: 0.22, side_streets: 6}
  highway: {length_m: 3000.0, min_curve_radius_m: 600.0}
  road: {lanes_per_direction: 1, lane_width_m: 3.5, parking_lane_m: 2.3, median_m: 0.0, shoulder_m: 0.0,
    sidewalk_width_m: 3.2, curb_height_m: 0.15, corner_radius_m: 6.0, speed_limit_mps: 13.9}
  markings: {centre_line: dashed, lane_lines: dashed, edge_lines: false, stop_lines: true, crosswalks: true}
  buildings: 322
  trees: {spacing_m: 13.0, probability: 0.65, min_height_m: 6.0, max_height_m: 11.0, roadside_belt: false}
  street_lights: {spacing_m: 32.0}
  signs: {probability: 0.7}
  parked_cars: 533
  traffic: {default: 40.0}
  ground: {margin_m: 600.0, far_ring: true, hills: 18}
  sky_color: [168, 196, 226]
  sun: {azimuth_deg: 135.0, elevation_deg: 48.0, strength: 0.62, ambient: 0.52}
  simulation: {}
  name: town
  seed: 0
  min_route_length_m: 210.8
  route_length_m: 436.530009417
  triangles: 141819
  grid_x_m: [-191.7, -120.4, -52.8, 10.3, 96.9, 191.7]
  grid_y_m: [-151.9, -75.7, -5.6, 60.6, 151.9]
  route_loop_nodes:
  - [4, 3]
  - [3, 3]
  - [3, 1]
  - [4, 1]
  blocks_used: [5, 4]
simulation:
  physics: {timestep_s: 0.002, integrator: implicitfast, control_rate_hz: 100.0, settle_s: 1.5, substeps_per_frame: 50,
    fps: 10.0, control_every_steps: 5, ground: plane}
  vehicle: {mass_total_kg: 1500.0, inertia_roll_kgm2: 550.0, inertia_pitch_kgm2: 2300.0, inertia_yaw_kgm2: 2600.0,
    wheelbase_m: 2.7, cg_to_front_axle_m: 1.2, cg_height_m: 0.55, track_m: 1.58, wheel_radius_m: 0.31,
    wheel_mass_kg: 22.0, wheel_spin_inertia_kgm2: 0.9, upright_mass_kg: 18.0, suspension_freq_front_hz: 1.35,
    suspension_freq_rear_hz: 1.5, suspension_damping_ratio: 0.35, suspension_travel_m: 0.09, antiroll_front_n_per_m: 14000.0,
    antiroll_rear_n_per_m: 8000.0, tyre_friction: 1.0, tyre_solref_timeconst_s: 0.01, wheel_bearing_damping_nms: 0.05,
    max_steer_rad: 0.61, steer_kp_nm_per_rad: 4000.0, steer_kv_nms_per_rad: 120.0, drive: rear, max_drive_torque_nm: 1600.0,
    max_power_w: 80000.0, max_brake_torque_nm: 6000.0, brake_front_share: 0.65, brake_kv_nms_per_rad: 4000.0,
    drag_area_m2: 0.65, rolling_resistance: 0.012, length_m: 4.5, width_m: 1.8, height_m: 1.45, corner_sprung_mass_front_kg: 372.222222222,
    spring_rate_front_n_per_m: 26781.1715424, damper_rate_front_ns_per_m: 2210.1104318, spring_ref_front_m: -0.136345790334,
    corner_sprung_mass_rear_kg: 297.777777778, spring_rate_rear_n_per_m: 26450.5397949, damper_rate_rear_ns_per_m: 1964.54260604,
    spring_ref_rear_m: -0.11044009017, sprung_mass_kg: 1340.0, cg_to_rear_axle_m: 1.5}
  controller: {lookahead_min_m: 3.0, lookahead_time_s: 0.45, lookahead_max_m: 15.0, steer_rate_max_rad_s: 0.6,
    speed_kp_per_s: 1.2, speed_ki_per_s2: 0.3, speed_integral_max_mps: 3.0, speed_preview_s: 0.3, curvature_smoothing_m: 2.0,
    profile_step_m: 0.5, curve_window_m: 4.0}
  driver: {cruise_factor: 0.843419658174, lat_accel_max_mps2: 2.23354755647, accel_mps2: 1.35369900873,
    decel_mps2: 2.17101114066, initial_speed_mps: 0.0, start_s_m: 0.0, stop_margin_m: 2.0}
  seed: 0
  body_frame:
    origin_in_chassis_m: [1.1077518387e-05, 0.0, -0.54945171335]
    rest_height_of_chassis_cg_m: 0.549451713462
    note: x forward, y left, z up; origin on the ground below the chassis centre of mass at rest
  route: {closed: true, points: 874, length_m: 436.530009417, laps_unrolled: 2, planned_max_speed_mps: 11.7235332486}
traffic:
  level: 40.0
  requested: {vehicles: 28, pedestrians: 24}
  actual: {vehicles: 28, pedestrians: 24}
  kinds: {car: 22, van: 4, truck: 0, bicycle: 2, person: 24}
  intersections: 30
  signalised: 12
  notes: []
  pedestrian_passes: 0
  model: kinematic MuJoCo mocap bodies, IDM car following, zone reservations, 2-phase traffic lights at
    a share of 4-way junctions
  ego_contacts: 0
  ego_stopped_frames: {}
  first_actor_id: 1565
  road_roughness: 0.0
  mask_parked: false
  objects_file: objects.txt (KITTI tracking style, see its header line)
weather: {kind: clear, density: 0.0}
random_streams: numpy SeedSequence([seed, crc32(name)]) for scene, route, ego, traffic, weather
pose_convention: left camera (image_2) to frame-0 camera, row-major 3x4, x right y down z forward
up_in_pose_frame: [0.0, -1.0, 0.0]
pixel_convention: pixel (u, v) is the ray K^-1 (u, v, 1); integer u, v are pixel centres
provenance: {vogen: 0.1.0, python: 3.11.7, machine: x86_64, numpy: 2.4.6, mujoco: 4.1.0, pyrender: 0.1.45,
  pyopengl: 3.1.10, opencv: 5.1.0.95, numba: 0.68.1, trimesh: 5.2.5, scipy: 1.17.1, colour_science: 0.4.7,
  gl_renderer: 'llvmpipe (LLVM 15.0.6, 256 bits); 4.5 (Core Profile) Mesa 22.3.6'}
frames: 3
encodings: {image_2: png rgb8 sRGB, image_3: png rgb8 sRGB, depth_2: 'png uint16 z-depth metres*256, 0
    = no depth', instance_2: 'png uint16 instance id, 0 = stuff, stable across frames', semantic_2: 'png
    uint8 Cityscapes trainId, 10 = sky, 255 = void', mask_2: 'png uint8 255 = dynamic actor, 0 = static',
  background_2: 'png rgb8 sRGB, dynamic actors removed', background_depth_2: 'png uint16 z-depth metres*256,
    dynamic actors removed', flow_2: 'png uint16x3 KITTI flow, frame t -> t+1 at the pixels of frame t:
    R = u*64 + 2^15, G = v*64 + 2^15 (px), B = valid 1/0 (OpenCV order B,G,R); u, v wherever depth_2 >
    0 (KITTI occ), valid = 1 where the point is seen at t+1 (KITTI noc): 0 where depth_2 = 0, outside
    frame t+1, occluded (depth at t+1 off by > max(0.05 m, 1 %)), u or v outside -512..511.98 px, and
    the whole last frame', flow_2_back: 'png uint16x3 KITTI flow, frame t -> t-1 at the pixels of frame
    t, as flow_2; the whole first frame invalid', flow_3: 'png uint16x3 KITTI flow of image_3, frame t
    -> t+1, as flow_2 (from image_3''s own depth)', disp_2: 'png uint16 KITTI disparity d*256, image_2
    -> image_3: d = fx * baseline_m / depth px, u_right = u - d, wherever depth_2 > 0; 0 = no depth or
    d > 255.99 px'}
poses_file: ../../poses/00.txt
sha256: {background_2/000000.png: 6ce5b314a39d4868fb1d96e12ff3567cf1d8d05e4775d55f966e8211dd0793fa, background_2/000001.png: 853b6ba682bb4224dabb9e32a785afdbe9ff08dd67928dde49484ddef74f5ae1,
  background_2/000002.png: 74261e72513ef8ac1e521f023c723e0717abe28bbd5d2f792fe24bb398f6f39b, background_depth_2/000000.png: 5868711d4f73ce2a51599dc0bae73efc726c78848000243b8ab9c8e7f74bf6a4,
  background_depth_2/000001.png: 7c093f52760f3f6aea1e26a5502cac862009d1e621089f2fbc21efc46516cfbc, background_depth_2/000002.png: a1569c5bee2548184600cb2b42dca42e17f88bdf987f1fe878c8b52a8ab82d3b,
  calib.txt: 6ab1dd129511abbc1eec2851f8714ada66c96166dd99a7b82622ad1c3f6767d6, depth_2/000000.png: 260d9a08e058e4a5ec11998fd393d84193101f2d9e77a9e66b8c19d5f66b7c35,
  depth_2/000001.png: 955b34504898a4530978a5d5c54a2fd30559def52ca2231ca67bceb8bcd1ceee, depth_2/000002.png: 612dab9251ff7481361ac78f660d9d047ee6e8204851888297c0997ab06f84a0,
  disp_2/000000.png: c3ae8ada8e264d779835d4246b2dade0235b79546f002cbd31f984d5e36885fd, disp_2/000001.png: 960e90561a936d35c13201ddef34db0be48eb0f2b45c7f6a8bd6b00da62c7739,
  disp_2/000002.png: b25d14d0297af961c388772f1f12c88991a3588d3ff7f3332cf3b70f2ce4b556, flow_2/000000.png: efde54ce78de43ab3b1a8643047709f0d5ecd41f4e8b9b08b32dc85f0e7d1235,
  flow_2/000001.png: a1d9884353bca5ac4a8f2c77e9be751398f0ddb98d5a5c1bc41bc1bdcff10a2f, flow_2/000002.png: b24a95b2dae9e99f0cd705c5169204896591f604cbcd3ed29dfe2ae8600ea8e3,
  flow_2_back/000000.png: b24a95b2dae9e99f0cd705c5169204896591f604cbcd3ed29dfe2ae8600ea8e3, flow_2_back/000001.png: 7e944421905cbbedc79a5a197dbcec902d0745839973e2c70601d6029fdc8c3c,
  flow_2_back/000002.png: ea5cd8c70508f302997e50fd7ee0cca2e998d04cbb623e67da80f913fce4929f, flow_3/000000.png: 5e7df145c5557ec82ea6b311801f6bb5e1449a3145aede8147c80a2ea88916e7,
  flow_3/000001.png: 266d39a1c575d3b50511f703b77f672a7f5d78811dc98d67b27d517e9b2c67be, flow_3/000002.png: b24a95b2dae9e99f0cd705c5169204896591f604cbcd3ed29dfe2ae8600ea8e3,
  image_2/000000.png: 1fdf95e5e857e4ae2abf2637761aebd38c4b9a285a87f308c9562612113d3e50, image_2/000001.png: a3f81de23582fe1f54a673cff5b25ca8b21f5726b19fbdefb3270e67497d3f4d,
  image_2/000002.png: 5cfd81b6223837cde071ae64a5d4bc78443f32d975059859f38044d1c8a366cd, image_3/000000.png: 606f079360ca2275232ab3195eb769217dc5d2b347e60d200ea5e8e8e2a2f35b,
  image_3/000001.png: 20da336199375d340cc30abcc91457fce306b9c860aa4ff383907a0f05c4189a, image_3/000002.png: 582ee4b0915e1ed980a55276f4525b172c273174321db8c7277e11fe4d644d78,
  instance_2/000000.png: de10a27f0ddabb1302688be8064233ab5e57b74aa7c6fcd815909e409f1ae23b, instance_2/000001.png: 8e20aebe6724981399bebd5c8eff0ef399917915401401e8db8841f3d332f428,
  instance_2/000002.png: 6170c0807035d031a0a3b971837ed2030f02b9a8eaea37560e0986817b38b885, mask_2/000000.png: 3bfd31822866fe5639da919a2358317124157520468bc7cff3fe82f7e55e42f6,
  mask_2/000001.png: 1bc0f38a740e6715aaf3645e53a043a9d4958291e881388b881f569ea74eb5be, mask_2/000002.png: b243933c4fb83f16f256f20e068524ddcdea5ef4ab55fbc4eb79f4a4b42e3a2c,
  objects.txt: 61ebf5e36e75c5d5d525c7da840d6e6e767007abb05a5f0f9d96ac39a48bc156, semantic_2/000000.png: cb77d6e6f8fc83af69a93161fb66e80d150f4a125848d244d2822fa64452d41c,
  semantic_2/000001.png: 59b1ad31b9a9001dd95daf09f01ae29d043e43572ac13a88f3fd4e52b804edc6, semantic_2/000002.png: 6efbee4109639169570661ab8c4fc9767a007413a6aadbe50cbe7803906d89eb,
  times.txt: 3b2d82f3252d0a197b14586fe7f650b6d3b120f3a53378277c64f15dfad2fd1d, ../../poses/00.txt: 31c897f804f0c05e827bc95f7919c28f060d29cb234f8b41719da7ac16c6ad12}
