"""selftouch: a simulated humanoid with artificial skin that learns to reach its own taxels."""

import os
import sys

# MuJoCo picks its OpenGL backend when it is first imported: on a Linux machine without a screen,
# headless EGL is the one that works (set MUJOCO_GL yourself to choose another).
if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

#: The package version (pyproject.toml reads it from here; importlib.metadata would cost 0.1 s at
#: every start of the command line).
__version__ = "0.1.0"

__all__ = ["__version__"]
