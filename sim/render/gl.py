"""Choice of the OpenGL platform for off-screen rendering, in one place, once per process.

MuJoCo and PyOpenGL fix their platform when first imported, so the choice must precede any
``import mujoco``. An explicit choice that cannot load fails with the reason and the valid
names; ``auto`` takes EGL where its libraries exist (a GPU's, or Mesa's software one), else
OSMesa, and logs what it picked.
"""

from __future__ import annotations

import ctypes.util
import logging
import os
import sys

from scenefam._renamed import renamed
from scenefam.errors import ScenefamError

logger = logging.getLogger(__name__)

GL_PLATFORMS = ("osmesa", "egl")
_NEEDS = {"osmesa": ("OSMesa",), "egl": ("EGL", "OpenGL")}
_DEBIAN = {"osmesa": "libosmesa6", "egl": "libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0"}
_chosen: str | None = None


def _missing_libraries(name: str) -> list[str]:
    return [lib for lib in _NEEDS[name] if ctypes.util.find_library(lib) is None]


def usable_platforms() -> list[str]:
    """The GL platforms whose libraries are present, in the order ``auto`` prefers them."""
    return [n for n in ("egl", "osmesa") if not _missing_libraries(n)]


def _imported_platform() -> str | None:
    """The platform mujoco's rendering was imported with, if it was imported already."""
    if "mujoco" not in sys.modules:
        return None
    from mujoco.rendering.classic import gl_context

    return gl_context._MUJOCO_GL or "glfw"


class GLChoiceError(ScenefamError, RuntimeError):
    """This process is already bound to another GL platform."""


def check_gl(gl: str) -> str:
    """``gl`` if it names a GL platform (``auto`` or one of GL_PLATFORMS), else ValueError."""
    if gl not in ("auto", *GL_PLATFORMS):
        raise ValueError(f"gl={gl!r} is not a GL platform; valid names: auto, {', '.join(GL_PLATFORMS)}")
    return gl


def configure_gl(gl: str = "auto") -> str:
    """Select the GL platform for this process and return its name.

    Raises ValueError for an unknown name or one whose libraries are missing, and
    GLChoiceError (a RuntimeError) when this process is bound to another platform.
    """
    global _chosen
    check_gl(gl)
    if _chosen is not None:
        if gl not in ("auto", _chosen):
            raise GLChoiceError(
                f"this process already renders with gl={_chosen!r}; one GL platform per process "
                f"(start a new process for gl={gl!r})"
            )
        return _chosen
    imported = _imported_platform()
    if imported is not None:
        if imported not in GL_PLATFORMS or gl not in ("auto", imported):
            raise GLChoiceError(
                f"mujoco was imported with MUJOCO_GL={imported!r} before scenefam selected gl={gl!r}; set "
                f"MUJOCO_GL to one of {', '.join(GL_PLATFORMS)} before importing mujoco, or import sim first"
            )
        name = imported
    elif gl == "auto":
        usable = usable_platforms()
        if not usable:
            raise ValueError(
                "no off-screen GL platform can load: install Debian's "
                f"{_DEBIAN['osmesa']} (osmesa) or {_DEBIAN['egl']} (egl)"
            )
        name = usable[0]
        logger.info("GL platform: auto picked %r (usable: %s)", name, ", ".join(usable))
    else:
        missing = _missing_libraries(gl)
        if missing:
            raise ValueError(
                f"gl={gl!r} cannot load: library {', '.join('lib' + m for m in missing)} not found "
                f"(Debian: apt-get install {_DEBIAN[gl]}); valid names: auto, {', '.join(GL_PLATFORMS)}"
            )
        name = gl
    os.environ["MUJOCO_GL"] = name
    os.environ["PYOPENGL_PLATFORM"] = name
    _chosen = name
    return name


def in_process_gl(gl: str) -> str:
    """The platform for rendering in this process, in a job whose worker processes take ``gl``:
    ``gl`` itself, or, where this process already renders with another (one platform a
    process), that one, logged. For studies that render live views in the calling process
    beside surveys rendered by workers."""
    check_gl(gl)
    if _chosen is not None and gl not in ("auto", _chosen):
        logger.info("this process renders with gl=%r; its workers use gl=%r", _chosen, gl)
        return _chosen
    return gl


__getattr__ = renamed(__name__, __name__, {"GL_BACKENDS": "GL_PLATFORMS", "usable_backends": "usable_platforms"})
