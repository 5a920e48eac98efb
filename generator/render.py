"""Offscreen rendering of a `World` with pyrender (OSMesa by default, EGL optional).

Two GL contexts, each with its own copy of the scene:
- the *colour* context renders RGB with 4x MSAA (anti-aliased like a real camera);
- the *label* context renders, without MSAA, per-vertex label colours that encode
  (semantic trainId, instance id) exactly, and the z-buffer that gives metric depth. Without MSAA no
  pixel blends two labels, and depth belongs to the same surface as the label.
Both use pyrender's unlit FLAT shader: lighting is baked into the vertex colours by scenes/ (the lit PBR
shader costs about 3x more per frame).

The static background of a frame is the same camera with every dynamic actor hidden; when no dynamic
actor is in view of the camera it is, by construction, identical to the frame and is not re-rendered.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os
import time
from dataclasses import dataclass

import numpy as np

from generator.errors import UserError
from scenes.world import CITYSCAPES_TRAIN_IDS, Actor, MeshGroup, World

SKY = CITYSCAPES_TRAIN_IDS["sky"]
# OpenCV camera (x right, y down, z forward) -> OpenGL camera (x right, y up, z backward).
CV_TO_GL = np.diag([1.0, -1.0, -1.0, 1.0])

_gl_platform: str | None = None


def configure_gl(platform: str = "osmesa") -> None:
    """Select the headless GL platform. Must run before pyrender/OpenGL are first imported."""
    global _gl_platform
    if platform not in ("osmesa", "egl"):
        raise UserError(f"unknown GL platform {platform!r}; use osmesa or egl")
    if _gl_platform is not None and _gl_platform != platform:
        raise UserError(f"GL platform already set to {_gl_platform}; use one platform per process")
    if platform == "osmesa" and ctypes.util.find_library("OSMesa") is None:
        raise UserError("the OSMesa library is missing: install it with 'apt-get install -y libosmesa6' "
                        "(or render with --gl egl)")
    if platform == "egl" and ctypes.util.find_library("EGL") is None:
        raise UserError("the EGL library is missing: install it with 'apt-get install -y libegl1 libegl-mesa0'")
    os.environ["PYOPENGL_PLATFORM"] = platform
    _gl_platform = platform


def _import_pyrender():
    if _gl_platform is None:
        configure_gl(os.environ.get("PYOPENGL_PLATFORM", "osmesa"))
    if not hasattr(np, "infty"):
        np.infty = np.inf  # pyrender 0.1.45 still uses np.infty, removed in NumPy 2
    _stable_context_ids()
    import pyrender

    return pyrender


def _stable_context_ids() -> None:
    """Make PyOpenGL's context id hashable by value.

    Under OSMesa/EGL, `OpenGL.contextdata.getContext()` returns a new ctypes pointer object on every
    call, hashed by identity. pyrender keys its shader cache on it, so every draw compiled and leaked a
    new shader program (about 10 MB and several ms per pass). Returning the pointer's address fixes both.
    """
    import OpenGL.contextdata as contextdata

    if getattr(contextdata.getContext, "_vogen_stable", False):
        return
    original = contextdata.getContext

    def get_context(context=None):
        ctx = original(context)
        try:
            return ctypes.cast(ctx, ctypes.c_void_p).value or ctx
        except (TypeError, ctypes.ArgumentError):
            return ctx

    get_context._vogen_stable = True
    contextdata.getContext = get_context


def encode_labels(semantic: np.ndarray, instance: np.ndarray) -> np.ndarray:
    """Per-vertex label colour: R = semantic trainId, G/B = instance id (high/low byte)."""
    instance = instance.astype(np.uint16)
    return np.stack([semantic.astype(np.uint8), (instance >> 8).astype(np.uint8),
                     (instance & 0xFF).astype(np.uint8)], axis=1)


@dataclass
class Camera:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    znear: float = 0.1
    zfar: float = 1000.0

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])


class Renderer:
    """Renders RGB, z-depth, semantic and instance images of a world from CV-convention camera poses."""

    def __init__(self, width: int, height: int, fx: float, fy: float, cx: float, cy: float,
                 gl: str = "osmesa", znear: float = 0.1, zfar: float = 1000.0):
        configure_gl(gl)
        self.pr = _import_pyrender()
        self.camera = Camera(width, height, fx, fy, cx, cy, znear, zfar)
        self._colour = self._make_context(msaa=True)
        self._label = self._make_context(msaa=False)
        self._actor_nodes: dict[int, tuple] = {}  # actor_id -> (colour node, label node)
        self._dynamic_ids: set[int] = set()
        self.timings: dict[str, float] = {}  # seconds per pass, accumulated (for benchmarks)

    # -- set-up -----------------------------------------------------------------------------------
    def _make_context(self, msaa: bool):
        pr = self.pr
        c = self.camera
        if msaa:
            renderer = _colour_only_renderer(pr, c.width, c.height)
        else:
            renderer = _single_sample_renderer(pr, c.width, c.height)
        scene = pr.Scene(bg_color=[0, 0, 0, 1], ambient_light=[1, 1, 1])
        # pyrender puts pixel centres at i + 0.5; KITTI/OpenCV put them at integer coordinates.
        # Shifting the principal point by half a pixel makes pixel (u, v) see the ray through
        # K^-1 (u, v, 1), the convention every consumer (warps, VO) assumes.
        cam = pr.IntrinsicsCamera(c.fx, c.fy, c.cx + 0.5, c.cy + 0.5, znear=c.znear, zfar=c.zfar)
        cam_node = scene.add(cam, pose=np.eye(4))
        order: list = []  # mesh nodes in insertion order
        # pyrender draws nodes in the order of a set (memory addresses), so where two surfaces tie in
        # depth the winner changed from one process to the next. A fixed order makes renders
        # byte-identical across runs.
        renderer._renderer._sorted_mesh_nodes = lambda _scene: order
        return {"renderer": renderer, "scene": scene, "cam": cam_node, "order": order}

    @staticmethod
    def _add_node(ctx, mesh, pose=None):
        node = ctx["scene"].add(mesh, pose=np.eye(4) if pose is None else pose)
        ctx["order"].append(node)
        return node

    def _primitive(self, group: MeshGroup, labels: bool):
        pr = self.pr
        if labels:
            colour = encode_labels(group.semantic, group.instance)
            material = pr.MetallicRoughnessMaterial(baseColorFactor=[1.0, 1.0, 1.0, 1.0])
            return pr.Primitive(positions=group.vertices, indices=group.faces, color_0=colour,
                                material=material)
        if group.texture is not None:
            tex = pr.Texture(source=np.ascontiguousarray(group.texture), source_channels="RGB")
            material = pr.MetallicRoughnessMaterial(baseColorTexture=tex,
                                                    baseColorFactor=[1.0, 1.0, 1.0, 1.0])
            return pr.Primitive(positions=group.vertices, indices=group.faces, texcoord_0=group.uv,
                                color_0=group.shade, material=material)
        material = pr.MetallicRoughnessMaterial(baseColorFactor=[1.0, 1.0, 1.0, 1.0])
        return pr.Primitive(positions=group.vertices, indices=group.faces, color_0=group.shade,
                            material=material)

    def load_world(self, world: World) -> None:
        """Upload the static geometry (one node per material group) and the actors."""
        sky = np.array(list(world.sky_color) + [255], dtype=np.float64) / 255.0
        self._colour["scene"].bg_color = sky
        for group in world.meshes:
            for ctx, labels in ((self._colour, False), (self._label, True)):
                self._add_node(ctx, self.pr.Mesh([self._primitive(group, labels)]))
        for actor in world.actors:
            self.add_actor(actor)

    def add_actor(self, actor: Actor) -> None:
        nodes = []
        for ctx, labels in ((self._colour, False), (self._label, True)):
            mesh = self.pr.Mesh([self._primitive(g, labels) for g in actor.meshes])
            nodes.append(self._add_node(ctx, mesh))
        self._actor_nodes[actor.actor_id] = tuple(nodes)
        if actor.dynamic:
            self._dynamic_ids.add(actor.actor_id)

    def set_actor_pose(self, actor_id: int, T_world_actor: np.ndarray) -> None:
        for ctx, node in zip((self._colour, self._label), self._actor_nodes[actor_id]):
            ctx["scene"].set_pose(node, T_world_actor)

    def set_actor_visible(self, actor_id: int, visible: bool) -> None:
        for node in self._actor_nodes[actor_id]:
            node.mesh.is_visible = visible

    # -- passes -----------------------------------------------------------------------------------
    def _draw(self, ctx, T_world_cam: np.ndarray):
        ctx["scene"].set_pose(ctx["cam"], T_world_cam @ CV_TO_GL)
        return ctx["renderer"].render(ctx["scene"], flags=self.pr.RenderFlags.FLAT)

    def render_rgb(self, T_world_cam: np.ndarray) -> np.ndarray:
        rgb, _ = self._draw(self._colour, T_world_cam)
        return rgb

    def render_labels(self, T_world_cam: np.ndarray) -> dict:
        """z-depth (float32 metres, 0 where nothing was hit), semantic (uint8), instance (uint16)."""
        enc, depth = self._draw(self._label, T_world_cam)
        sky = depth <= 0
        semantic = enc[..., 0].copy()
        semantic[sky] = SKY
        instance = (enc[..., 1].astype(np.uint16) << 8) | enc[..., 2].astype(np.uint16)
        instance[sky] = 0
        return {"depth": depth.astype(np.float32), "semantic": semantic, "instance": instance}

    def render(self, T_world_cam: np.ndarray) -> dict:
        out = self.render_labels(T_world_cam)
        out["rgb"] = self.render_rgb(T_world_cam)
        return out

    def render_frame(self, T_world_cam: np.ndarray, T_world_right: np.ndarray | None = None) -> dict:
        """Every pass of one frame: rgb, rgb_right, depth, semantic, instance, mask,
        background_rgb, background_depth."""
        clock = time.perf_counter
        t0 = clock()
        out = self.render_labels(T_world_cam)
        t1 = clock()
        out["rgb"] = self.render_rgb(T_world_cam)
        t2 = clock()
        self._tick("labels_depth", t1 - t0)
        self._tick("rgb_left", t2 - t1)
        if T_world_right is not None:
            out["rgb_right"] = self.render_rgb(T_world_right)
            self._tick("rgb_right", clock() - t2)
        t3 = clock()
        dynamic_ids = np.array(sorted(self._dynamic_ids), dtype=np.uint16)
        mask = np.isin(out["instance"], dynamic_ids) if len(dynamic_ids) else np.zeros(
            out["instance"].shape, dtype=bool)
        out["mask"] = mask
        if mask.any():
            for aid in self._dynamic_ids:
                self.set_actor_visible(aid, False)
            try:
                out["background_rgb"] = self.render_rgb(T_world_cam)
                out["background_depth"] = self.render_labels(T_world_cam)["depth"]
            finally:
                for aid in self._dynamic_ids:
                    self.set_actor_visible(aid, True)
            self._tick("background", clock() - t3)
        else:
            # No dynamic actor covers any pixel: the background render would be this very render.
            out["background_rgb"] = out["rgb"]
            out["background_depth"] = out["depth"]
        return out

    def _tick(self, name: str, seconds: float) -> None:
        self.timings[name] = self.timings.get(name, 0.0) + seconds

    def close(self) -> None:
        for ctx in (self._colour, self._label):
            ctx["renderer"].delete()


def _single_sample_renderer(pr, width: int, height: int):
    """An OffscreenRenderer whose framebuffer has one sample (no MSAA), so label colours stay exact.

    pyrender hard-codes 4 samples in its main framebuffer; we create the renderer, then swap the
    renderbuffer allocation for this instance only.
    """
    import pyrender.renderer as prr

    r = pr.OffscreenRenderer(width, height)
    inner = r._renderer
    original = inner._configure_main_framebuffer

    def configure_single_sample():
        real = prr.glRenderbufferStorageMultisample

        def one_sample(target, _samples, fmt, w, h):
            return real(target, 0, fmt, w, h)

        prr.glRenderbufferStorageMultisample = one_sample
        try:
            original()
        finally:
            prr.glRenderbufferStorageMultisample = real

    inner._configure_main_framebuffer = configure_single_sample
    return r


def _colour_only_renderer(pr, width: int, height: int):
    """An OffscreenRenderer (4x MSAA) that reads back only colour: the colour passes never need the
    z-buffer, and pyrender's depth read and linearisation cost about as much as the draw itself."""
    from OpenGL import GL

    r = pr.OffscreenRenderer(width, height)
    inner = r._renderer

    def read_colour(scene, flags):
        w, h = inner._main_fb_dims
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, inner._main_fb_ms)
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, inner._main_fb)
        GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, inner._main_fb)
        buf = GL.glReadPixels(0, 0, w, h, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
        colour = np.frombuffer(buf, dtype=np.uint8).reshape(h, w, 3)
        return np.ascontiguousarray(colour[::-1]), None

    inner._read_main_framebuffer = read_colour
    return r
