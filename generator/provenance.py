"""What made the data: software versions and the GL renderer, recorded in vogen.yaml `provenance`.

The frozen regression cases compare outputs across machines; when they differ, this block says which
library moved. `vogen bench regress` and the determinism checks ignore it (it names the machine's
software, not the data).
"""
from __future__ import annotations

import platform
import sys
from importlib import metadata

from generator import __version__

# distribution name -> key in vogen.yaml; torch only when it was imported (training, inpainting)
PACKAGES = {"numpy": "numpy", "mujoco": "mujoco", "pyrender": "pyrender", "PyOpenGL": "pyopengl",
            "opencv-python-headless": "opencv", "numba": "numba", "trimesh": "trimesh", "scipy": "scipy",
            "colour-science": "colour_science"}


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def provenance(gl_renderer: str | None = None) -> dict:
    """vogen, Python and library versions of this process; `gl_renderer` is GL_RENDERER's string."""
    out = {"vogen": __version__, "python": platform.python_version(), "machine": platform.machine()}
    for dist, key in PACKAGES.items():
        v = _version(dist)
        if v is not None:
            out[key] = v
    if "torch" in sys.modules:
        out["torch"] = _version("torch") or str(getattr(sys.modules["torch"], "__version__", "unknown"))
    if gl_renderer:
        out["gl_renderer"] = gl_renderer
    return out
