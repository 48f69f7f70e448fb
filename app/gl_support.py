"""Whether an OpenGL context can be made here (the 3D view needs one; offscreen Qt has none)."""
from __future__ import annotations

from functools import lru_cache


@lru_cache(maxsize=1)
def gl_status() -> tuple[bool, str]:
    """(available, reason). Creates and makes current a context on an offscreen surface; never
    touches GL when that fails (rendering without a context crashes)."""
    from PySide6.QtGui import QGuiApplication, QOffscreenSurface, QOpenGLContext

    app = QGuiApplication.instance()
    if app is None:
        return False, "no Qt application"
    platform = QGuiApplication.platformName()
    if platform in ("offscreen", "minimal", "vnc"):
        return False, f"the '{platform}' Qt platform has no OpenGL"
    ctx = QOpenGLContext()
    if not ctx.create():
        return False, "no OpenGL context could be created"
    surface = QOffscreenSurface()
    surface.setFormat(ctx.format())
    surface.create()
    if not surface.isValid() or not ctx.makeCurrent(surface):
        return False, "an OpenGL context could not be made current"
    ctx.doneCurrent()
    return True, ""


def gl_available() -> bool:
    return gl_status()[0]
