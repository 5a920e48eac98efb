"""A four-wheeled car for MuJoCo: its parameters, its MJCF, and a handle to read and drive it.

Each car is one MJCF fragment whose names all carry a prefix (``"ego/..."``, later ``"car7/..."``),
so any number of cars can live in one model (see ``generator.simulation.build_model``).

Body tree of one car (x forward, y left, z up)::

    chassis (free joint; explicit mass/inertia; box geom that collides with nothing by default)
      upright_fl (slide z = suspension spring/damper, hinge z = steering)   wheel_fl (hinge y = spin)
      upright_fr (slide z, hinge z)                                           wheel_fr (hinge y)
      upright_rl (slide z)                                                    wheel_rl (hinge y)
      upright_rr (slide z)                                                    wheel_rr (hinge y)

Wheels are spheres (cheap and robust against a plane and, later, a heightfield); the contact's
Coulomb friction is the tyre. The suspension is a vertical slide joint with a linear spring whose
``springref`` preloads it so the chassis rests at the design height (joint position 0). Steering is
a position servo on each front upright (Ackermann angles computed by the handle); drive is a torque
motor on the driven wheels; brakes are ``damper`` actuators on all wheels (torque = -kv * ctrl *
spin rate, clamped to the brake's maximum torque), which are smooth through zero speed and which
the implicit integrator treats stably.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from generator.errors import UserError


class VehicleParameterError(UserError, ValueError):
    """A vehicle parameter of a preset is unknown or out of range (one line)."""

CORNERS = ("fl", "fr", "rl", "rr")
GRAVITY = 9.81

# Passenger car of ~1500 kg (a compact sedan like a VW Passat / Golf class), SI units.
DEFAULT_VEHICLE = {
    "mass_total_kg": 1500.0,          # chassis + 4 x (upright + wheel)
    "inertia_roll_kgm2": 550.0,       # sprung-mass inertia about x (roll)
    "inertia_pitch_kgm2": 2300.0,     # about y (pitch)
    "inertia_yaw_kgm2": 2600.0,       # about z (yaw)
    "wheelbase_m": 2.70,
    "cg_to_front_axle_m": 1.20,       # 55.6 % of the weight on the front axle
    "cg_height_m": 0.55,              # chassis centre of mass above the ground at rest
    "track_m": 1.58,
    "wheel_radius_m": 0.31,
    "wheel_mass_kg": 22.0,
    "wheel_spin_inertia_kgm2": 0.9,
    "upright_mass_kg": 18.0,          # hub, knuckle, brake: the rest of the unsprung mass
    "suspension_freq_front_hz": 1.35,  # sprung natural frequency (sets the spring rate)
    "suspension_freq_rear_hz": 1.50,
    "suspension_damping_ratio": 0.35,
    "suspension_travel_m": 0.09,      # bump/rebound stop from the rest position
    "antiroll_front_n_per_m": 14000.0,  # anti-roll bar: stiffness on (left - right) travel
    "antiroll_rear_n_per_m": 8000.0,
    "tyre_friction": 1.0,
    "tyre_solref_timeconst_s": 0.01,  # MuJoCo contact softness (the tyre's vertical compliance)
    "wheel_bearing_damping_nms": 0.05,
    "max_steer_rad": 0.61,            # 35 degrees at the road wheels
    "steer_kp_nm_per_rad": 4000.0,
    "steer_kv_nms_per_rad": 120.0,
    "drive": "rear",                  # "rear", "front" or "all"
    "max_drive_torque_nm": 1600.0,    # at the wheels, total (engine torque x gearing)
    "max_power_w": 80000.0,
    "max_brake_torque_nm": 6000.0,    # total over the four wheels
    "brake_front_share": 0.65,
    "brake_kv_nms_per_rad": 4000.0,   # brake damper gain at full pedal (torque saturates first)
    "drag_area_m2": 0.65,             # Cd * A
    "rolling_resistance": 0.012,
    "length_m": 4.50,
    "width_m": 1.80,
    "height_m": 1.45,
}


def resolve_vehicle(overrides: dict | None) -> dict:
    """The default car with `overrides` applied; unknown keys raise VehicleParameterError."""
    p = dict(DEFAULT_VEHICLE)
    for k, v in (overrides or {}).items():
        if k not in p:
            raise VehicleParameterError(f"unknown vehicle parameter {k!r}; known: {', '.join(sorted(p))}")
        p[k] = v
    if p["drive"] not in ("rear", "front", "all"):
        raise VehicleParameterError(f"vehicle drive must be 'rear', 'front' or 'all', not {p['drive']!r}")
    for k in ("mass_total_kg", "wheelbase_m", "track_m", "wheel_radius_m", "cg_height_m",
              "suspension_freq_front_hz", "suspension_freq_rear_hz"):
        if not float(p[k]) > 0:
            raise VehicleParameterError(f"vehicle parameter {k} must be > 0, got {p[k]!r}")
    if not 0 < float(p["cg_to_front_axle_m"]) < float(p["wheelbase_m"]):
        raise VehicleParameterError("vehicle cg_to_front_axle_m must lie between 0 and wheelbase_m")
    return _derive(p)


def _derive(p: dict) -> dict:
    """Add the derived quantities (spring rates, dampers, preloads, masses) to the parameters."""
    L, a = float(p["wheelbase_m"]), float(p["cg_to_front_axle_m"])
    b = L - a
    unsprung = float(p["upright_mass_kg"]) + float(p["wheel_mass_kg"])
    sprung = float(p["mass_total_kg"]) - 4 * unsprung
    if sprung <= 0:
        raise VehicleParameterError("vehicle mass_total_kg must exceed the four wheels' unsprung mass")
    corner_sprung = {"front": sprung * b / L / 2, "rear": sprung * a / L / 2}
    zeta = float(p["suspension_damping_ratio"])
    for axle in ("front", "rear"):
        m = corner_sprung[axle]
        w = 2 * math.pi * float(p[f"suspension_freq_{axle}_hz"])
        k = m * w * w
        p[f"corner_sprung_mass_{axle}_kg"] = m
        p[f"spring_rate_{axle}_n_per_m"] = k
        p[f"damper_rate_{axle}_ns_per_m"] = 2 * zeta * math.sqrt(k * m)
        # spring force on the wheel at rest (q = 0) must carry the corner's sprung weight
        p[f"spring_ref_{axle}_m"] = -m * GRAVITY / k
    p["sprung_mass_kg"] = sprung
    p["cg_to_rear_axle_m"] = b
    return p


def _fmt(*xs: float) -> str:
    return " ".join(repr(float(x)) for x in xs)


def yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    return (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


def vehicle_mjcf(prefix: str, p: dict, x: float, y: float, yaw: float,
                 rgba: str = "0.7 0.1 0.1 1", chassis_collides: bool = False) -> dict[str, str]:
    """MJCF fragments {"worldbody", "tendon", "actuator"} of one car whose chassis starts at (x, y),
    heading `yaw`, resting at its design height. `p` comes from `resolve_vehicle`."""
    a, b = float(p["cg_to_front_axle_m"]), float(p["cg_to_rear_axle_m"])
    h, r, t = float(p["cg_height_m"]), float(p["wheel_radius_m"]), float(p["track_m"])
    # chassis geometry (only for looks / later car-car contact; inertia is explicit)
    box_len, box_w, box_h = float(p["length_m"]), float(p["width_m"]), float(p["height_m"]) - 0.15
    box_z = 0.15 + box_h / 2 - h           # from 0.15 m ground clearance up
    box_x = 0.0                            # the body box is centred on the centre of mass
    ct = "2" if chassis_collides else "0"
    body = [
        f'<body name="{prefix}/chassis" pos="{_fmt(x, y, h)}" quat="{_fmt(*yaw_quat(yaw))}">',
        f'  <freejoint name="{prefix}/root"/>',
        f'  <inertial pos="0 0 0" mass="{float(p["sprung_mass_kg"])!r}" '
        f'diaginertia="{_fmt(p["inertia_roll_kgm2"], p["inertia_pitch_kgm2"], p["inertia_yaw_kgm2"])}"/>',
        f'  <geom name="{prefix}/body" type="box" size="{_fmt(box_len / 2, box_w / 2, box_h / 2)}" '
        f'pos="{_fmt(box_x, 0, box_z)}" contype="{ct}" conaffinity="{ct}" mass="0" rgba="{rgba}"/>',
    ]
    mu = float(p["tyre_friction"])
    solref = f'{float(p["tyre_solref_timeconst_s"])!r} 1'
    travel = float(p["suspension_travel_m"])
    for c in CORNERS:
        front = c[0] == "f"
        axle = "front" if front else "rear"
        cx = a if front else -b
        cy = t / 2 if c[1] == "l" else -t / 2
        k = p[f"spring_rate_{axle}_n_per_m"]
        d = p[f"damper_rate_{axle}_ns_per_m"]
        q0 = p[f"spring_ref_{axle}_m"]
        body += [
            f'  <body name="{prefix}/upright_{c}" pos="{_fmt(cx, cy, r - h)}">',
            f'    <joint name="{prefix}/susp_{c}" type="slide" axis="0 0 1" stiffness="{k!r}" '
            f'springref="{q0!r}" damping="{d!r}" limited="true" range="{_fmt(-travel, travel)}" '
            f'armature="0.1"/>',
        ]
        if front:
            body.append(f'    <joint name="{prefix}/steer_{c}" type="hinge" axis="0 0 1" limited="true" '
                        f'range="{_fmt(-1.2 * p["max_steer_rad"], 1.2 * p["max_steer_rad"])}" '
                        f'damping="5" armature="0.5"/>')
        m_u = float(p["upright_mass_kg"])
        body += [
            f'    <inertial pos="0 0 0" mass="{m_u!r}" diaginertia="0.4 0.4 0.4"/>',
            f'    <body name="{prefix}/wheel_{c}">',
            f'      <joint name="{prefix}/spin_{c}" type="hinge" axis="0 1 0" '
            f'damping="{float(p["wheel_bearing_damping_nms"])!r}"/>',
            f'      <inertial pos="0 0 0" mass="{float(p["wheel_mass_kg"])!r}" '
            f'diaginertia="{_fmt(0.6 * p["wheel_spin_inertia_kgm2"], p["wheel_spin_inertia_kgm2"], 0.6 * p["wheel_spin_inertia_kgm2"])}"/>',
            f'      <geom name="{prefix}/tyre_{c}" type="sphere" size="{r!r}" contype="1" conaffinity="0" '
            f'condim="3" friction="{mu!r} 0.005 0.0001" solref="{solref}" mass="0" rgba="0.1 0.1 0.1 1"/>',
            '    </body>',
            '  </body>',
        ]
    body.append('</body>')

    acts = []
    ms = float(p["max_steer_rad"])
    for c in ("fl", "fr"):
        acts.append(f'<position name="{prefix}/steer_{c}" joint="{prefix}/steer_{c}" '
                    f'kp="{float(p["steer_kp_nm_per_rad"])!r}" kv="{float(p["steer_kv_nms_per_rad"])!r}" '
                    f'ctrlrange="{_fmt(-ms, ms)}" ctrllimited="true"/>')
    driven = driven_corners(p)
    tmax = float(p["max_drive_torque_nm"]) / len(driven)
    for c in driven:
        acts.append(f'<motor name="{prefix}/drive_{c}" joint="{prefix}/spin_{c}" gear="1" '
                    f'ctrlrange="{_fmt(-tmax, tmax)}" ctrllimited="true"/>')
    for c in CORNERS:
        share = float(p["brake_front_share"]) if c[0] == "f" else 1 - float(p["brake_front_share"])
        tb = float(p["max_brake_torque_nm"]) * share / 2
        acts.append(f'<damper name="{prefix}/brake_{c}" joint="{prefix}/spin_{c}" '
                    f'kv="{float(p["brake_kv_nms_per_rad"])!r}" ctrlrange="0 1" '
                    f'forcerange="{_fmt(-tb, tb)}" forcelimited="true"/>')
    # anti-roll bars: a fixed tendon (left travel - right travel) with a spring, per axle
    tendons = []
    for axle, (l, r_) in (("front", ("fl", "fr")), ("rear", ("rl", "rr"))):
        k = float(p[f"antiroll_{axle}_n_per_m"])
        if k > 0:
            tendons.append(f'<fixed name="{prefix}/antiroll_{axle}" stiffness="{k!r}" springlength="0">'
                           f'<joint joint="{prefix}/susp_{l}" coef="1"/><joint joint="{prefix}/susp_{r_}" coef="-1"/>'
                           f'</fixed>')
    return {"worldbody": "\n".join(body), "tendon": "\n".join(tendons), "actuator": "\n".join(acts)}


def driven_corners(p: dict) -> tuple[str, ...]:
    return {"rear": ("rl", "rr"), "front": ("fl", "fr"), "all": CORNERS}[p["drive"]]


@dataclass
class VehicleState:
    """What a controller sees of its car (world frame, SI)."""
    t: float
    x: float                 # chassis centre of mass
    y: float
    yaw: float
    speed: float             # forward speed (m/s, signed)
    lateral_speed: float
    yaw_rate: float          # rad/s about world z
    rear_axle_xy: np.ndarray  # (2,) centre of the rear axle (pure pursuit's reference point)
    front_axle_xy: np.ndarray


@dataclass
class Command:
    """What a controller asks of its car."""
    steer: float             # bicycle-model road-wheel angle, rad, positive = left
    drive_torque: float      # total at the driven wheels, N m (>= 0)
    brake: float             # 0..1 of the brakes' maximum


class VehicleHandle:
    """Indices of one car inside a compiled model, its state read-out and its command write-in."""

    def __init__(self, model, prefix: str, p: dict):
        import mujoco  # not at the top: see generator.simulation.Simulation (validation needs no MuJoCo)

        self.prefix, self.p = prefix, p
        obj = mujoco.mjtObj
        self.body_id = mujoco.mj_name2id(model, obj.mjOBJ_BODY, f"{prefix}/chassis")
        j = mujoco.mj_name2id(model, obj.mjOBJ_JOINT, f"{prefix}/root")
        if self.body_id < 0 or j < 0:
            raise KeyError(f"no car {prefix!r} in the model")
        self.qpos_adr = int(model.jnt_qposadr[j])
        self.qvel_adr = int(model.jnt_dofadr[j])
        self.spin_dof = np.array([model.jnt_dofadr[mujoco.mj_name2id(model, obj.mjOBJ_JOINT, f"{prefix}/spin_{c}")]
                                  for c in CORNERS])
        self.susp_qpos = np.array([model.jnt_qposadr[mujoco.mj_name2id(model, obj.mjOBJ_JOINT, f"{prefix}/susp_{c}")]
                                   for c in CORNERS])

        def act(name):
            i = mujoco.mj_name2id(model, obj.mjOBJ_ACTUATOR, f"{prefix}/{name}")
            if i < 0:
                raise KeyError(name)
            return i
        self.steer_act = np.array([act("steer_fl"), act("steer_fr")])
        self.driven = driven_corners(p)
        self.drive_act = np.array([act(f"drive_{c}") for c in self.driven])
        self.brake_act = np.array([act(f"brake_{c}") for c in CORNERS])
        self.L = float(p["wheelbase_m"])
        self.a = float(p["cg_to_front_axle_m"])
        self.b = float(p["cg_to_rear_axle_m"])
        self.half_track = float(p["track_m"]) / 2
        self.max_steer = float(p["max_steer_rad"])
        self.max_torque = float(p["max_drive_torque_nm"])
        self.max_power = float(p["max_power_w"])
        self.radius = float(p["wheel_radius_m"])
        fs = float(p["brake_front_share"])
        self.brake_max = float(p["max_brake_torque_nm"]) / 2 * np.array([fs, fs, 1 - fs, 1 - fs])
        self.brake_kv = float(p["brake_kv_nms_per_rad"])

    # ----- read -----
    def pose(self, data) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,), rotation (3, 3)) of the chassis frame (at its centre of mass)."""
        return data.xpos[self.body_id].copy(), data.xmat[self.body_id].reshape(3, 3).copy()

    def velocity(self, data) -> tuple[np.ndarray, np.ndarray]:
        """(linear velocity of the chassis CoM, angular velocity), both in the world frame."""
        v = data.qvel[self.qvel_adr:self.qvel_adr + 3].copy()
        w_local = data.qvel[self.qvel_adr + 3:self.qvel_adr + 6]
        R = data.xmat[self.body_id].reshape(3, 3)
        return v, R @ w_local

    def state(self, data, t: float) -> VehicleState:
        pos, R = self.pose(data)
        v, w = self.velocity(data)
        fwd = R[:, 0]
        yaw = math.atan2(fwd[1], fwd[0])
        c, s = math.cos(yaw), math.sin(yaw)
        vf = c * v[0] + s * v[1]
        vl = -s * v[0] + c * v[1]
        xy = pos[:2]
        h = np.array([c, s])
        return VehicleState(t=t, x=float(pos[0]), y=float(pos[1]), yaw=yaw, speed=vf, lateral_speed=vl,
                            yaw_rate=float(w[2]), rear_axle_xy=xy - self.b * h, front_axle_xy=xy + self.a * h)

    # ----- write -----
    def apply(self, data, cmd: Command, state: VehicleState) -> None:
        """Write `cmd` into the actuators: Ackermann steering, power-limited drive, brakes, and the
        rolling and aerodynamic resistance as an external force on the chassis."""
        delta = min(max(cmd.steer, -self.max_steer), self.max_steer)
        kappa = math.tan(delta) / self.L
        wl = self.half_track
        data.ctrl[self.steer_act[0]] = math.atan(self.L * kappa / (1 - kappa * wl))
        data.ctrl[self.steer_act[1]] = math.atan(self.L * kappa / (1 + kappa * wl))
        torque = min(max(cmd.drive_torque, 0.0), self.max_torque)
        wheel_speed = max(abs(state.speed), 1.0) / self.radius
        torque = min(torque, self.max_power / wheel_speed)
        data.ctrl[self.drive_act] = torque / len(self.drive_act)
        # brake: a damper (torque = kv * ctrl * |spin|, clamped to the corner's maximum); choose
        # ctrl so the torque is the requested fraction of the maximum at the current spin rate
        frac = min(max(cmd.brake, 0.0), 1.0)
        if frac <= 0.0:
            data.ctrl[self.brake_act] = 0.0
        else:
            spin = np.abs(data.qvel[self.spin_dof])
            data.ctrl[self.brake_act] = np.minimum(frac * self.brake_max / (self.brake_kv * spin + 1e-9), 1.0)
        # resistance: rolling (smoothed through zero speed) + aerodynamic drag, opposite to motion
        p = self.p
        v = state.speed
        f = (float(p["rolling_resistance"]) * float(p["mass_total_kg"]) * GRAVITY * math.tanh(v / 0.3)
             + 0.5 * 1.2 * float(p["drag_area_m2"]) * v * abs(v))
        c, s = math.cos(state.yaw), math.sin(state.yaw)
        data.xfrc_applied[self.body_id, 0] = -f * c
        data.xfrc_applied[self.body_id, 1] = -f * s

    def resistance(self, speed: float) -> float:
        """The resistive force (N) the controller's feed-forward compensates at `speed`."""
        p = self.p
        return (float(p["rolling_resistance"]) * float(p["mass_total_kg"]) * GRAVITY * math.tanh(speed / 0.3)
                + 0.5 * 1.2 * float(p["drag_area_m2"]) * speed * abs(speed))
