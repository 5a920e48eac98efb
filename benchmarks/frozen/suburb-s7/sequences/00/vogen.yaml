vogen_version: 0.1.0
seed: 7
preset: suburb
sequence: '00'
fps: 10.0
camera: {width: 310, height: 94, fx: 179.56918614, fy: 179.714, cx: 151.675880741, cy: 46.303925, baseline_m: 0.54,
  height_m: 1.65, forward_m: 0.8}
gl: osmesa
stereo: true
scene:
  layout: curved
  blocks: {x: 5, y: 4, min_size_m: 62.0, max_size_m: 95.0, outer_m: 60.0}
  curved: {radius_m: 185.0, wobble: 0.24, side_streets: 7}
  highway: {length_m: 3000.0, min_curve_radius_m: 600.0}
  road: {lanes_per_direction: 1, lane_width_m: 3.3, parking_lane_m: 2.2, median_m: 0.0, shoulder_m: 0.0,
    sidewalk_width_m: 2.2, curb_height_m: 0.15, corner_radius_m: 5.0, speed_limit_mps: 11.1}
  markings: {centre_line: dashed, lane_lines: dashed, edge_lines: false, stop_lines: true, crosswalks: false}
  buildings: 119
  trees: {spacing_m: 9.0, probability: 0.75, min_height_m: 6.0, max_height_m: 13.0, roadside_belt: false}
  street_lights: {spacing_m: 40.0}
  signs: {probability: 0.7}
  parked_cars: 84
  traffic: {default: 25.0}
  ground: {margin_m: 600.0, far_ring: false, hills: 26}
  sky_color: [160, 192, 228]
  sun: {azimuth_deg: 135.0, elevation_deg: 48.0, strength: 0.62, ambient: 0.52}
  simulation: {}
  name: suburb
  seed: 7
  min_route_length_m: 218.0
  route_length_m: 1184.76604151
  triangles: 89606
  loop_mean_radius_m: 185.0
  side_streets_built: 7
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
  driver: {cruise_factor: 0.808745188438, lat_accel_max_mps2: 2.07925308256, accel_mps2: 1.04226054175,
    decel_mps2: 2.13868387893, initial_speed_mps: 0.0, start_s_m: 0.0, stop_margin_m: 2.0}
  seed: 7
  body_frame:
    origin_in_chassis_m: [1.10775184154e-05, 0.0, -0.54945171335]
    rest_height_of_chassis_cg_m: 0.549451713462
    note: x forward, y left, z up; origin on the ground below the chassis centre of mass at rest
  route: {closed: true, points: 2370, length_m: 1184.76604151, laps_unrolled: 2, planned_max_speed_mps: 8.97707159166}
traffic:
  level: 25.0
  requested: {vehicles: 18, pedestrians: 15}
  actual: {vehicles: 18, pedestrians: 15}
  kinds: {car: 13, van: 1, truck: 3, bicycle: 1, person: 15}
  intersections: 7
  signalised: 0
  notes: []
  pedestrian_passes: 0
  model: kinematic MuJoCo mocap bodies, IDM car following, zone reservations, 2-phase traffic lights at
    a share of 4-way junctions
  ego_contacts: 0
  ego_stopped_frames: {}
  first_actor_id: 735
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
sha256: {background_2/000000.png: 86a9409a616a283b5ac58e6f6f2bca579c0be687b67dac724027577074a874b9, background_2/000001.png: 6cf752a9eb4cb8afdef6d75a385f8d3228d79c9799434c6720b6407cbcaea474,
  background_2/000002.png: 6dc78ab6db4a5730b7eccde5da85c45516adecabd331b7e2a237595cc2b9510a, background_2/000003.png: 3f4c4dedb9e597432f3c095eca2e9527ac97a6421c6ec9c6ef993b5154842276,
  background_2/000004.png: ba8d472e1bd40dc684d0e3c83f8df9ec031df72783b8d3f408695c2a795de5d1, background_depth_2/000000.png: 7e58831bf4559295df8c22559eb430a6610da49900ce30eecf1858c174126c91,
  background_depth_2/000001.png: dd32410f75c7815c1b114672302e8f861dd11de6ab5f716b61c0e345cfe20e24, background_depth_2/000002.png: 8af2d573eb010ecd5d60d3db5f376c2f808a9016923d04e32d3a93cb911a6081,
  background_depth_2/000003.png: 1f885f395df8ad0c5736648746cf5df021410c4099617b6330643e4c2a8142c6, background_depth_2/000004.png: e22c1ff79165fa1c3e724edeff0c453208ef41420f9adb6ef82c9d04eb5b3987,
  calib.txt: 6ab1dd129511abbc1eec2851f8714ada66c96166dd99a7b82622ad1c3f6767d6, depth_2/000000.png: fae38f7e2ca9ce39a4b883a770b9bbab8a188d262b6349a84afc8f406d705715,
  depth_2/000001.png: 4e67619fa820eb27699bf57a7f25249b4e9a7d93a93265152b95a7653a40d422, depth_2/000002.png: 079e2313e17308c9c4cfb0b12c3ea4a35354961078a61de65bcadc108e684ba4,
  depth_2/000003.png: 03f4cf1a4b66a12ce75c95c6d85224f4550dde5a7057ec6662754ac33cbe05a8, depth_2/000004.png: f6018712ac1cb0839c7a1f5d36086c25157427282bd3d2a2262430ff3c87002e,
  disp_2/000000.png: 9198b826dd8377bed4b2c55bc1564236b7ff1db6463fcfee1b87381a73b80b00, disp_2/000001.png: 5d8681de89d1d02de3d15c799a6464010775a603d0e12252dc4c4b47848d8c6e,
  disp_2/000002.png: 6b321d1e558e791f232cf47006b5c93d00022615cc2090c8ddf19e85daadf3f3, disp_2/000003.png: 674e870f41d99e857e12407523747731061a4c3d4342265887dd5c5d43d95333,
  disp_2/000004.png: 566425ae2860e2e0b095f0afbb75655d79ee8dc59d93d8cd71d76ab482dd8167, flow_2/000000.png: e32da2fe52d80d5c478d42793ba617a133f48e654b422b5bcbcfb3600864dd6c,
  flow_2/000001.png: 0f8a92f8297dbd84b7621cc3028bef27361f4c9ea55d9c1ac12a1839ce6b00d8, flow_2/000002.png: 9fb2599c5b92675d3b0fb570ae9a9a0898045bcde468510f44fb2bc10d28ef6a,
  flow_2/000003.png: 26a1f0f546de3ecc2249b90270dbde07d2f5123be8c4ecb0afae7574ba1ff09b, flow_2/000004.png: b24a95b2dae9e99f0cd705c5169204896591f604cbcd3ed29dfe2ae8600ea8e3,
  flow_2_back/000000.png: b24a95b2dae9e99f0cd705c5169204896591f604cbcd3ed29dfe2ae8600ea8e3, flow_2_back/000001.png: ad77ff8e29b3def6ab6adf7d7d6cf3312078b3ea7555eef2e02d913f0a16b7c9,
  flow_2_back/000002.png: 261e3639dfd5e95f83f7e18de7ea2dc20a0573a76fbad174a352b0dd6c59ce59, flow_2_back/000003.png: f3df5ad16ef1fd1af143482c5941f2c70db722427d89a4ce69b3275f5abe0596,
  flow_2_back/000004.png: ca729adac1adde9fd621cc36941e84436d0306bacbf3ac4c6f0ad61c84e72438, flow_3/000000.png: b42a707174b0f7f1cbc4917cba0f3837fb138a79c39b39825b097bf395172692,
  flow_3/000001.png: a975ebc61b9be160317458e2194cec5d699d0b9cd892809462c8c80002ca2226, flow_3/000002.png: 5204c0f01fc161c5841ceeda12d42015c90d16d3c3978d58fa1145e8b1c381ee,
  flow_3/000003.png: 8edcc50624b319e34c0f585b4e831e7a1e0f867f970513a385ae9f9cf7b57af9, flow_3/000004.png: b24a95b2dae9e99f0cd705c5169204896591f604cbcd3ed29dfe2ae8600ea8e3,
  image_2/000000.png: c20ce7d6baa1deb5967f55b2a6d7ba17fafed9b1d73be79d3f4643c989256367, image_2/000001.png: e8255d6e2b8ee125cf592d02e81d5e9f32e0df8f67c4c171009b2f42af588778,
  image_2/000002.png: 8b5f8825f3a781e22fe7658f414f8b66bc3fba5b76ca0ed96b45e245f61e498e, image_2/000003.png: e4312775afff0338fac65228928ea9b2917423636aafce24178e65f894595d7e,
  image_2/000004.png: 7624e959cce2cfe69ea55fd255928df77fd0b94329945379dde7713745e936f6, image_3/000000.png: e3fa2f6bc040e7c45139121027b592472f606da9944be37b2235c2ca587ef937,
  image_3/000001.png: 4221862c9f9b9d7f40f7f5ea917d0e053fd36f8df5db358513726602b04bf864, image_3/000002.png: 0f6c39d6867ee81927e0786ebcb57cc4896274b3908f0c8aa72affd368ccbd56,
  image_3/000003.png: d6d9b4666e576bcec8a3c04cf6f8156c427fc6dcacb3285e183eaa5123f01d23, image_3/000004.png: 4df8996aac773444fd3c3667b5917f02304c7aeafe02eb1c5345ffaef9767c87,
  instance_2/000000.png: c6e677bf81e2b004ed46084d2e7142bf289e7b48b6948bb594606066e10919f6, instance_2/000001.png: d81d58ce3427fdfbc0eda2c81ca02ddbb013442ff0b6f2de37fddaee135b431d,
  instance_2/000002.png: c829cae56e417deda8a276ee072c4b0470080e35b72aec3318f02ad3233b6d28, instance_2/000003.png: ab3e5bccced4c7af24cd940ffe2e3792933e883b088d6a928803e00cf54e9baa,
  instance_2/000004.png: 648f318ffb9b001eb0b7cf9d130db5aa1259d254574a667f05742e816ce406c1, mask_2/000000.png: 49c2ca9f366854524478c060cd379c4d504153526610a2d3d20551f63e1ab36b,
  mask_2/000001.png: 307a0eba40943ed1688e396626ada1201b9ce1fa9b608faa75805dab537d7f52, mask_2/000002.png: b2857781dd01d3135e15e2675842e09beedcbcaf80ba8d3b7c7f99cf773cc6e1,
  mask_2/000003.png: 54b1bebb897c0073d44521c040fe4ef4d34943c9122da051549d902d82aec853, mask_2/000004.png: 6cc9ef85e9ef513ddc36ce8327847ead0a7b25a968fd73d3f3f11fe898abbce3,
  objects.txt: 628a733349557814423526db393c12b8f3659decd848e73ddb1c18f00eda18fc, semantic_2/000000.png: bfae385885c08a1783654fcf485e685cbb8726f8af523a7320385b23587d883e,
  semantic_2/000001.png: 364296426fa778e33b75b04dee4b492c9cc7c15738f5cf8838edd66f42f29b9d, semantic_2/000002.png: a7ff710e7f147ed692406266ef88677bde6bc53d97f2b5c62b2001d75cb78de1,
  semantic_2/000003.png: 8f61667a2459e2fc8f058c2c69bb3634f880d78d8650691c46572731b715fdde, semantic_2/000004.png: 6f26486cd629ecd2fc33fb01a69cb3dc183918908bd8423e90cb408a1ede4aa3,
  times.txt: 68630956d07e51e157a0231854060a215a09550b61a37609632069bfb9aa2738, ../../poses/00.txt: c4230aadd38c48f5e18019d5b70748be9e75f5d946ab8ada64d8cb00248477be}
