vogen_version: 0.1.0
seed: 3
preset: highway
sequence: '00'
fps: 10.0
camera: {width: 310, height: 94, fx: 179.56918614, fy: 179.714, cx: 151.675880741, cy: 46.303925, baseline_m: 0.54,
  height_m: 1.65, forward_m: 0.8}
gl: osmesa
stereo: true
scene:
  layout: highway
  blocks: {x: 5, y: 4, min_size_m: 62.0, max_size_m: 95.0, outer_m: 60.0}
  curved: {radius_m: 180.0, wobble: 0.22, side_streets: 6}
  highway: {length_m: 3200.0, min_curve_radius_m: 700.0}
  road: {lanes_per_direction: 2, lane_width_m: 3.75, parking_lane_m: 0.0, median_m: 4.0, shoulder_m: 2.8,
    sidewalk_width_m: 0.0, curb_height_m: 0.15, corner_radius_m: 6.0, speed_limit_mps: 27.8}
  markings: {centre_line: none, lane_lines: dashed, edge_lines: true, stop_lines: false, crosswalks: false}
  buildings: 2
  trees: {spacing_m: 7.0, probability: 0.85, min_height_m: 8.0, max_height_m: 16.0, roadside_belt: true}
  street_lights: {spacing_m: 60.0}
  signs: {probability: 1.0}
  parked_cars: 0
  traffic: {default: 30.0}
  ground: {margin_m: 600.0, far_ring: false, hills: 40}
  sky_color: [158, 190, 226]
  sun: {azimuth_deg: 135.0, elevation_deg: 40.0, strength: 0.62, ambient: 0.52}
  simulation: {}
  name: highway
  seed: 3
  min_route_length_m: 218.0
  route_length_m: 2360.56681288
  triangles: 226356
  highway_length_m: 3200.0
  noise_barriers: 4
  overpasses: 3
  roadside_trees: 1285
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
  driver: {cruise_factor: 0.871097740758, lat_accel_max_mps2: 2.36710782585, accel_mps2: 1.09688529441,
    decel_mps2: 1.95742786562, initial_speed_mps: 0.0, start_s_m: 0.0, stop_margin_m: 2.0}
  seed: 3
  body_frame:
    origin_in_chassis_m: [1.10775183657e-05, 0.0, -0.54945171335]
    rest_height_of_chassis_cg_m: 0.549451713462
    note: x forward, y left, z up; origin on the ground below the chassis centre of mass at rest
  route: {closed: false, points: 4723, length_m: 2360.56681288, laps_unrolled: 1, planned_max_speed_mps: 24.2165171931}
traffic:
  level: 30.0
  requested: {vehicles: 21, pedestrians: 0}
  actual: {vehicles: 21, pedestrians: 0}
  kinds: {car: 16, van: 5, truck: 0, bicycle: 0, person: 0}
  intersections: 0
  signalised: 0
  notes: []
  pedestrian_passes: 0
  model: kinematic MuJoCo mocap bodies, IDM car following, zone reservations, 2-phase traffic lights at
    a share of 4-way junctions
  ego_contacts: 0
  ego_stopped_frames: {}
  first_actor_id: 1361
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
frames: 5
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
sha256: {background_2/000000.png: f12db40d9f13d2c57e3985be3461383df3bd13c592bae2dc9a3355526c666647, background_2/000001.png: 8748c018849e5b677459a5d9b61335ed752197e863714a2a96432024bcb72226,
  background_2/000002.png: 8ece62728fb1cab1e59977680b089a8140eb809f47148903ad421c07b2757361, background_2/000003.png: 119ea07a10b22817d324020101d258d99c185896bb7c64c225e73a5aa1aca6a8,
  background_2/000004.png: 6b2ffef67dada6e61c109ac2b73300928e2fc7a4ad0fc7a87c42c54765f0dff6, background_depth_2/000000.png: 8616aa5e410089b1ae4e6301e6ee5ef153633e5335881a8f226ba4bfca4ae1ab,
  background_depth_2/000001.png: 790512b4bc7bb1cb20ef12ee7b6488141c7d70679f8a7fddcc8da5dc1c402aae, background_depth_2/000002.png: 6027ba41a4c9def6c56f3874d357dfa84255f485919b30276a575490ce7db803,
  background_depth_2/000003.png: 2a5bb7db7eb3a80237dfac5d19d5b525cb960dc4ad0c4cea5ce32c611f42a08a, background_depth_2/000004.png: 6eec51e49ed302e522a01bd631d30ab4ef58d3870972d069a6460db018a1e259,
  calib.txt: 6ab1dd129511abbc1eec2851f8714ada66c96166dd99a7b82622ad1c3f6767d6, depth_2/000000.png: ef544e7c32690573c7055111573ed77e2e9c63312bf66e5bf151fde4d9130e76,
  depth_2/000001.png: 201674863ddf6388156beafad4f2d3a6b96b74915ee98300e3d3773017b5896a, depth_2/000002.png: c42b35104b8d73003c24e246aa939c414be0e03d95af5c3aa24174c64a2b72e9,
  depth_2/000003.png: 6b69ad270a3216fce659b08b53b2169eee2163dcab5d1fe43ac28bdd1411775c, depth_2/000004.png: 961d4e24895c49fbcbf72ec187a2bcec0e65518f00df10b206113047c70e3463,
  disp_2/000000.png: b64c600137d74a2bb7aba02892d302119ba78f7fbd166275ac855502680ee715, disp_2/000001.png: 30578f9b61d61268877bc40fb1ce33d3b10cae813709a085115fbc35d6b80da2,
  disp_2/000002.png: 2ca2a0f0ce8df5fcadfec0008e6a5d4c4e44ace64e99413e6d2d5685613ae2ec, disp_2/000003.png: 508632c7dc0da9a185ac9a163a5df84ab8462cba4467f8700fc84a4ab6dbd06b,
  disp_2/000004.png: e85d075a84c9e2725f10206f9cec17b7244bc9a867b6dece57dfff328af7bc65, flow_2/000000.png: 7c2e680af34da1e5dcf6e93cd74ed7edfae4f527c4f0352f4ca610623a086011,
  flow_2/000001.png: 8fdd559092096b44e05b9d2848f4375c07e797901db8dd4c1c4167532118e215, flow_2/000002.png: 787d8fc211eee31841b3247878692f794192061967e100817271348dff0ff835,
  flow_2/000003.png: ef4d7ae2a4a07e57eb73758f8198f4d91e5a9ed69c56afda88d5b380f15e4f75, flow_2/000004.png: b24a95b2dae9e99f0cd705c5169204896591f604cbcd3ed29dfe2ae8600ea8e3,
  flow_2_back/000000.png: b24a95b2dae9e99f0cd705c5169204896591f604cbcd3ed29dfe2ae8600ea8e3, flow_2_back/000001.png: d78dd82ff0ecf03ae6cb7d6578365ff01e01b20db13d154d6a589fdc46f0493d,
  flow_2_back/000002.png: 08ab30fbd243e77e903d86dbe6fbcef317197711a07cc5c9445a84ad101e757f, flow_2_back/000003.png: bf6b7c710d46bfb660601c4a33df69689e646aef11c68d344b6e69a22ed9bd8b,
  flow_2_back/000004.png: 6c7e25065f89fe77f06eab5d45fa361b6db3cd99279878a8ee2cd31632577240, flow_3/000000.png: 145eb9a2f531e5b7a6d7c4c46573988ace2ccc5a971f5967b4380e975b4ca16e,
  flow_3/000001.png: 9bdb7225fb59a2cec8ebe745ab7b59f1bc8280d1942f4bbb43e7e6b0719a2316, flow_3/000002.png: 0477f7adaedda63ca73c185994bee2717d8a517d7e27089f8cbe2bae10946d00,
  flow_3/000003.png: a6044fedb06f6bcdf3c04604c76f31cf8af4a4c1d247d475409a9bceb534cd8b, flow_3/000004.png: b24a95b2dae9e99f0cd705c5169204896591f604cbcd3ed29dfe2ae8600ea8e3,
  image_2/000000.png: df4466f7337d8a2646003721f8f28373e081d3098724ffcef564e5c2bea52e86, image_2/000001.png: 02a533b38b5c035f354013f3cc5e2e8ab3c90b9b92ecc234e979f056228721ca,
  image_2/000002.png: 96b3ae646f66a98b3af5b521c997c38abff4cc1af97d3021efbdf3d43fcb1238, image_2/000003.png: 7d3994da0a2c369f34baed12c2d3b46c8800ff9a63a4cecb604879998362d7df,
  image_2/000004.png: 58ba7b5db5d855570ff6f252144aa1a3cda98e2874271f4d6c52e1f4f0982258, image_3/000000.png: c7cf8669847a4cf8a35c5cb3dd1dc3cd92bab871bbd9ca7c844978dc57d5f86c,
  image_3/000001.png: 4fe8606905ddd16d1c2555d45d63a90977ad3f6e6fd58d7212efb5ec401da76e, image_3/000002.png: 36e399c4acf01c3c50fc9ed49aed4a788944449b50b74a125f56516527979238,
  image_3/000003.png: 9a7666a60e3887997e36c4c728d5ddf35770ab7504e2a2398cb8bd4c5b3e40b5, image_3/000004.png: a709c824f6861c549a2932160dcdb370344e5adde41d787676e304bd75877433,
  instance_2/000000.png: df369219fbc85728dc5f0543de228fc1a2ea0587ead06dcaba301fb020567822, instance_2/000001.png: aab3831c57db5969a787ddba5218d895d09f194bd3b4cf17b6d38a69272a2fb4,
  instance_2/000002.png: e6758162b34dae191bcae61d023507447341f030813c7b06c5c60fe62031513b, instance_2/000003.png: d6a5f4efcbebc4a67ff6c81cd85e1b2afddf3f0e0b15898c4e04f5244cb61b74,
  instance_2/000004.png: 1bf0e70b8c0748d9ac36463a4592b7fd80473389aa71c3446807a2794b158ab0, mask_2/000000.png: 074638a0f2dadbc8a0018f98e80d310ff7fd617a2b1beeab152ca32d12211e01,
  mask_2/000001.png: 8700cea1353359c12ebcf318411b9473e6db98cb040d023125c87639085fe4c3, mask_2/000002.png: 21df37f7daf800a801ca90fea0a37b63f1254e383ed4d5f8dda7c3018541a6cd,
  mask_2/000003.png: 53fb67cfba88f3817c6e30f8ca410eab736d1d98fd55abd790f4504acb7f8dbc, mask_2/000004.png: f9dbb744a8ad75c97b43addae4237c1f15fc3c52266cb18a3a73fd046693b459,
  objects.txt: 4d5e2dd036fb3cae8f902cc52d20f07f3820d5b5d43a1dc466fbaf74680e052b, semantic_2/000000.png: 40d68ef8b89c239c540346b96821d57ec89977669e4fd57dff9c0e50f80542d0,
  semantic_2/000001.png: c04b67e3bf820c16eaba07ab845165c1e84e9ae7d879974a0d804d295bbb5f48, semantic_2/000002.png: 9d3d70b6869690549e7b5123cfa778f447cdf3b2a0e2b60735e45bee38ba68ca,
  semantic_2/000003.png: b9f24a8bf263674d4bb7cd3999511babef5ec53f231efc7ab769f281d2895197, semantic_2/000004.png: 94de769e5609efc2b6cd3528ac9b7a38b1276566e625783ed31fd6dcd1c261fe,
  times.txt: 68630956d07e51e157a0231854060a215a09550b61a37609632069bfb9aa2738, ../../poses/00.txt: 4eade6bb4cff51eef612ee7b110a93c89c4eef10d15e5776faa0164eb4c3ece0}
