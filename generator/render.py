"""Offscreen rendering of a `World` with pyrender (OSMesa by default, EGL optional).

Two GL contexts, each with its own copy of the scene:
- the *colour* context renders RGB; with framebuffer objects (EGL) through pyrender's 4x MSAA buffer.
  pyrender's OSMesa platform renders to the window buffer instead, which has one sample, so under
  OSMesa (the default) colour is not anti-aliased: mipmapped textures limit texture aliasing, edges
  stay hard;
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
    if platform == "osmesa":
        from OpenGL import osmesa

        if not hasattr(osmesa, "OSMesaCreateContextAttribs"):
            # pyrender 0.1.45 pins PyOpenGL 3.1.0, whose binding lacks this; a plain
            # `pip install -e .` puts that version back.
            import sys

            raise UserError(f"PyOpenGL is too old for OSMesa rendering (pyrender's pin 3.1.0): run "
                            f"'{sys.executable} -m pip install PyOpenGL==3.1.10' (bash run.sh does)")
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
        self._actor_nodes: dict[int, tuple] = {}  # actor_id -> (colour node, label node) [unbatched]
        self._dynamic_ids: set[int] = set()
        # Batched actors (default): all actors' geometry of a frame is merged into one mesh per
        # material in the colour context and one in the label context (dynamic and static actors
        # apart, so the background pass can hide the dynamic ones): a few nodes for any number of
        # actors, rebuilt only when a pose changes. See `_sync_actors`.
        self.batch_actors = True
        self._actors: dict[int, Actor] = {}
        self._actor_pose: dict[int, np.ndarray] = {}
        self._actor_visible: dict[int, bool] = {}
        self._batch_nodes: dict[bool, list] = {True: [], False: []}   # dynamic? -> [(ctx, node)]
        self._batch_dirty = False
        self._tex_cache: dict = {}
        self.mask_extra_ids: set[int] = set()   # static ids that go into the mask too (--mask-parked)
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
        ctx = {"renderer": renderer, "scene": scene, "cam": cam_node, "order": order}
        self._install_roi(ctx, depth=not msaa)
        return ctx

    def _install_roi(self, ctx, depth: bool) -> None:
        """Let a pass draw and read back only a rectangle (`self._roi`, image coordinates x0, y0, x1, y1
        exclusive): the GL scissor limits rasterisation, so the background pass costs in proportion
        to the area the dynamic actors cover. Pixels inside the rectangle are exactly those of a full
        render (the scissor does not change rasterisation)."""
        from OpenGL import GL

        inner = ctx["renderer"]._renderer
        configure, read = inner._configure_forward_pass_viewport, inner._read_main_framebuffer
        self._roi = None
        self._roi_colour_depth = False   # the colour context also reads depth (background pass)

        def configure_roi(flags):
            configure(flags)
            if self._roi is None:
                GL.glDisable(GL.GL_SCISSOR_TEST)
                return
            x0, y0, x1, y1 = self._roi
            GL.glEnable(GL.GL_SCISSOR_TEST)
            GL.glScissor(x0, self.camera.height - y1, x1 - x0, y1 - y0)

        def read_roi(scene, flags):
            if self._roi is None:
                return read(scene, flags)
            w, h = inner._main_fb_dims
            x0, y0, x1, y1 = self._roi
            gy, rw, rh = h - y1, x1 - x0, y1 - y0
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, inner._main_fb_ms)
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, inner._main_fb)
            GL.glBlitFramebuffer(x0, gy, x1, gy + rh, x0, gy, x1, gy + rh, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR)
            if depth:
                GL.glBlitFramebuffer(x0, gy, x1, gy + rh, x0, gy, x1, gy + rh, GL.GL_DEPTH_BUFFER_BIT,
                                     GL.GL_NEAREST)
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, inner._main_fb)
            buf = GL.glReadPixels(x0, gy, rw, rh, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
            colour = np.ascontiguousarray(np.frombuffer(buf, dtype=np.uint8).reshape(rh, rw, 3)[::-1])
            if not depth:
                return colour, None
            cam = scene.main_camera_node.camera
            return colour, _read_depth_rect(x0, gy, rw, rh, cam.znear, cam.zfar)

        inner._configure_forward_pass_viewport = configure_roi
        inner._read_main_framebuffer = read_roi

        # Platforms without framebuffer objects (OSMesa) render to the default buffer and pyrender reads
        # it with read_color_buf / read_depth_buf: the same rectangle there, and no depth read at all
        # for the colour context (its passes never use depth).
        read_colour_buf, read_depth_buf = inner.read_color_buf, inner.read_depth_buf

        def colour_buf():
            if self._roi is None:
                return read_colour_buf()
            x0, y0, x1, y1 = self._roi
            h = inner.viewport_height
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
            GL.glReadBuffer(GL.GL_FRONT)
            buf = GL.glReadPixels(x0, h - y1, x1 - x0, y1 - y0, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
            return np.ascontiguousarray(np.frombuffer(buf, dtype=np.uint8).reshape(y1 - y0, x1 - x0, 3)[::-1])

        def depth_buf():
            if not depth and not (self._roi is not None and self._roi_colour_depth):
                return None
            if self._roi is None:
                return read_depth_buf()
            x0, y0, x1, y1 = self._roi
            h = inner.viewport_height
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
            GL.glReadBuffer(GL.GL_FRONT)
            return _read_depth_rect(x0, h - y1, x1 - x0, y1 - y0, inner._latest_znear, inner._latest_zfar)

        inner.read_color_buf, inner.read_depth_buf = colour_buf, depth_buf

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
        if self.batch_actors:
            self._actors[actor.actor_id] = actor
            self._actor_pose[actor.actor_id] = np.eye(4)
            self._actor_visible[actor.actor_id] = True
            if actor.dynamic:
                self._dynamic_ids.add(actor.actor_id)
            self._batch_dirty = True
            return
        nodes = []
        for ctx, labels in ((self._colour, False), (self._label, True)):
            mesh = self.pr.Mesh([self._primitive(g, labels) for g in actor.meshes])
            nodes.append(self._add_node(ctx, mesh))
        self._actor_nodes[actor.actor_id] = tuple(nodes)
        if actor.dynamic:
            self._dynamic_ids.add(actor.actor_id)

    def set_actor_pose(self, actor_id: int, T_world_actor: np.ndarray) -> None:
        if self.batch_actors:
            self._actor_pose[actor_id] = np.asarray(T_world_actor, np.float64)
            self._batch_dirty = True
            return
        for ctx, node in zip((self._colour, self._label), self._actor_nodes[actor_id]):
            ctx["scene"].set_pose(node, T_world_actor)

    def set_actor_visible(self, actor_id: int, visible: bool) -> None:
        if self.batch_actors:
            self._actor_visible[actor_id] = bool(visible)
            self._batch_dirty = True
            return
        for node in self._actor_nodes[actor_id]:
            node.mesh.is_visible = visible

    # -- passes -----------------------------------------------------------------------------------
    def _texture(self, group: MeshGroup):
        key = (group.name, id(group.texture))
        tex = self._tex_cache.get(key)
        if tex is None:
            tex = self.pr.Texture(source=np.ascontiguousarray(group.texture), source_channels="RGB")
            self._tex_cache[key] = (tex, group.texture)   # keep the array alive: id() stays unique
            return tex
        return tex[0]

    def _sync_actors(self, T_world_cam: np.ndarray) -> None:
        """Rebuild the merged actor meshes after a pose change (actors far behind the camera or
        beyond zfar are left out: they cannot cover a pixel)."""
        if not self._batch_dirty:
            return
        pr = self.pr
        for dyn in (True, False):
            for ctx, node in self._batch_nodes[dyn]:
                ctx["scene"].remove_node(node)
                ctx["order"].remove(node)
            self._batch_nodes[dyn] = []
        T_cam_world = np.linalg.inv(T_world_cam)
        zfar = self.camera.zfar
        for dyn in (True, False):
            colour: dict = {}
            label = []
            for aid in sorted(self._actors):
                a = self._actors[aid]
                if a.dynamic != dyn or not self._actor_visible[aid]:
                    continue
                T = self._actor_pose[aid]
                pc = T_cam_world[:3, :3] @ T[:3, 3] + T_cam_world[:3, 3]
                r = 0.5 * float(np.hypot(np.hypot(a.length_m, a.width_m), a.height_m)) + 2.0
                if pc[2] < -r or float(np.linalg.norm(pc)) > zfar + r:
                    continue
                R, t = T[:3, :3].astype(np.float32), T[:3, 3].astype(np.float32)
                for g in a.meshes:
                    v = g.vertices @ R.T + t
                    key = (g.name, id(g.texture) if g.texture is not None else None)
                    colour.setdefault(key, []).append((g, v))
                    label.append((g, v))
            if not label:
                continue
            for key, items in colour.items():
                g0 = items[0][0]
                pos, idx, uv, shade, off = [], [], [], [], 0
                for g, v in items:
                    pos.append(v)
                    idx.append(g.faces + off)
                    off += len(v)
                    shade.append(g.shade)
                    if g0.texture is not None:
                        uv.append(g.uv)
                kw = dict(positions=np.concatenate(pos), indices=np.concatenate(idx), color_0=np.concatenate(shade))
                if g0.texture is not None:
                    mat = pr.MetallicRoughnessMaterial(baseColorTexture=self._texture(g0),
                                                       baseColorFactor=[1.0, 1.0, 1.0, 1.0])
                    kw["texcoord_0"] = np.concatenate(uv)
                else:
                    mat = pr.MetallicRoughnessMaterial(baseColorFactor=[1.0, 1.0, 1.0, 1.0])
                node = self._add_node(self._colour, pr.Mesh([pr.Primitive(material=mat, **kw)]))
                self._batch_nodes[dyn].append((self._colour, node))
            pos, idx, col, off = [], [], [], 0
            for g, v in label:
                pos.append(v)
                idx.append(g.faces + off)
                off += len(v)
                col.append(encode_labels(g.semantic, g.instance))
            mat = pr.MetallicRoughnessMaterial(baseColorFactor=[1.0, 1.0, 1.0, 1.0])
            prim = pr.Primitive(positions=np.concatenate(pos), indices=np.concatenate(idx),
                                color_0=np.concatenate(col), material=mat)
            node = self._add_node(self._label, pr.Mesh([prim]))
            self._batch_nodes[dyn].append((self._label, node))
        self._batch_dirty = False

    def _hide_dynamic(self, hidden: bool) -> None:
        if self.batch_actors:
            for _ctx, node in self._batch_nodes[True]:
                node.mesh.is_visible = not hidden
        else:
            for aid in self._dynamic_ids:
                for node in self._actor_nodes[aid]:
                    node.mesh.is_visible = not hidden

    def _draw(self, ctx, T_world_cam: np.ndarray):
        if self._batch_dirty:
            self._sync_actors(T_world_cam)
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
        # id -> flag look-up tables (much cheaper than np.isin on every pixel)
        lut = np.zeros(65536, bool)
        lut[list(self._dynamic_ids)] = True
        dyn = lut[out["instance"]] if self._dynamic_ids else None
        if self.mask_extra_ids:
            lut[list(self.mask_extra_ids)] = True
            mask = lut[out["instance"]]
        else:
            mask = dyn if dyn is not None else np.zeros(out["instance"].shape, dtype=bool)
        out["mask"] = mask
        if dyn is not None and dyn.any():
            # Only the rectangle around the dynamic pixels (plus a margin for anti-aliased edges) can
            # differ from the frame: render the background there, take the frame elsewhere.
            rows, cols = np.flatnonzero(dyn.any(axis=1)), np.flatnonzero(dyn.any(axis=0))
            c = self.camera
            roi = (max(int(cols[0]) - 3, 0), max(int(rows[0]) - 3, 0), min(int(cols[-1]) + 4, c.width),
                   min(int(rows[-1]) + 4, c.height))
            x0, y0, x1, y1 = roi
            self._hide_dynamic(True)
            self._roi = roi
            # Without framebuffer objects (OSMesa) the colour context is single-sampled like the label
            # context: its z-buffer is the label pass's z-buffer, so one draw gives colour and depth.
            single = not self._colour["renderer"]._platform.supports_framebuffers()
            self._roi_colour_depth = single
            try:
                bg_rgb, bg_depth = self._draw(self._colour, T_world_cam)
                if not single:
                    _, bg_depth = self._draw(self._label, T_world_cam)
            finally:
                self._roi = None
                self._roi_colour_depth = False
                self._hide_dynamic(False)
            out["background_rgb"] = out["rgb"].copy()
            out["background_rgb"][y0:y1, x0:x1] = bg_rgb
            out["background_depth"] = out["depth"].copy()
            out["background_depth"][y0:y1, x0:x1] = bg_depth
            self._tick("background", clock() - t3)
        else:
            # No dynamic actor covers any pixel: the background render would be this very render.
            out["background_rgb"] = out["rgb"]
            out["background_depth"] = out["depth"]
        return out

    def _tick(self, name: str, seconds: float) -> None:
        self.timings[name] = self.timings.get(name, 0.0) + seconds

    def gl_renderer(self) -> str:
        """GL_RENDERER and GL_VERSION of the colour context (e.g. 'llvmpipe (LLVM 15.0.6, 256 bits);
        4.5 (Core Profile) Mesa 22.3.6'): rasterisers differ, so vogen.yaml records which one drew."""
        from OpenGL import GL

        self._colour["renderer"]._platform.make_current()
        parts = [GL.glGetString(name) for name in (GL.GL_RENDERER, GL.GL_VERSION)]
        return "; ".join(p.decode("ascii", "replace") for p in parts if p)

    def close(self) -> None:
        """Free both contexts. Under EGL they share one EGLDisplay (eglGetDisplay returns the same
        handle), and pyrender's EGL teardown ends with eglTerminate(display), which left the second
        context unusable: its delete failed with EGL_BAD_DISPLAY after a complete render. Each
        context is destroyed here, and the display is left initialised (other renderers of this
        process may use it; the process's exit releases it)."""
        for ctx in (self._colour, self._label):
            r = ctx["renderer"]
            if getattr(r, "_platform", None) is None:   # closed already
                continue
            if hasattr(r._platform, "_egl_display"):
                _keep_egl_display(r._platform)
            r.delete()


def _keep_egl_display(platform) -> None:
    """Make pyrender's EGLPlatform.delete_context destroy its context but not terminate the shared
    display (see Renderer.close)."""
    def delete_context():
        from OpenGL.EGL import EGL_NO_CONTEXT, EGL_NO_SURFACE, eglDestroyContext, eglMakeCurrent

        if platform._egl_display is not None and platform._egl_context is not None:
            eglMakeCurrent(platform._egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT)
            eglDestroyContext(platform._egl_display, platform._egl_context)
        platform._egl_context = None
        platform._egl_display = None

    platform.delete_context = delete_context


def _read_depth_rect(x: int, y: int, w: int, h: int, znear: float, zfar: float) -> np.ndarray:
    """Read a rectangle (GL window coordinates) of the bound read buffer's z-buffer as metric z-depth,
    top row first, 0 where nothing was drawn; linearised exactly as pyrender does for full frames."""
    from OpenGL import GL

    zb = GL.glReadPixels(x, y, w, h, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT)
    z = np.frombuffer(zb, dtype=np.float32).reshape(h, w)[::-1].copy()
    inf = z == 1.0
    z = 2.0 * z - 1.0
    z = (2.0 * znear * zfar) / (zfar + znear - z * (zfar - znear))
    z[inf] = 0.0
    return z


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
