"""Whether pybullet's GUI can open here, asked before pybullet is.

On Linux the GUI needs an X server, and without one pybullet ends the whole process from
C (exit status 1, "cannot connect to X server" on stderr): nothing upstream can catch it.
:func:`require_display` opens and closes a connection to the display with Xlib first (what
pybullet would do) and raises a typed error instead. Other platforms open their own
windows and are not checked.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

from tamp_wipe.core.errors import TampWipeError


class DisplayUnavailable(TampWipeError):
    """The GUI was asked for but no display can be opened."""


def require_display() -> None:
    """Return if pybullet's GUI can open a window here.

    Raises:
        DisplayUnavailable: On Linux: ``DISPLAY`` is unset, libX11 is missing, or the X
            server it names cannot be reached.
    """
    if not sys.platform.startswith("linux"):
        return
    hint = "(run without --gui, or under xvfb-run)"
    display = os.environ.get("DISPLAY", "")
    if not display:
        raise DisplayUnavailable(f"the GUI needs a display and DISPLAY is not set {hint}")
    lib = ctypes.util.find_library("X11")
    if lib is None:
        raise DisplayUnavailable(f"the GUI needs libX11, which is not installed {hint}")
    try:
        x11 = ctypes.CDLL(lib)
    except OSError as exc:
        raise DisplayUnavailable(f"the GUI needs libX11, which cannot be loaded ({exc}) {hint}") from None
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = x11.XOpenDisplay(display.encode())
    if not handle:
        raise DisplayUnavailable(f"cannot connect to the X display {display!r} {hint}")
    x11.XCloseDisplay(handle)
