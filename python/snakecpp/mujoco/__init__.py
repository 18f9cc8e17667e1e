"""The MuJoCo physics benches of snakecpp: MJCF generation, the simulated robots, and the engines that put them
behind the C++ loop (``snakecpp simulate --engine mujoco``), planar and 3D (the handcart).

``import mujoco`` happens only inside this subpackage, so ``import snakecpp`` works without it.

    from snakecpp.mujoco import MujocoRobot, RobotParams, ObjectParams, build_mjcf, pitch_targets
    engine = make_engine(cfg, loop, out_dir)     # what snakecpp.simulate(..., engine="mujoco") runs
"""
import ctypes.util as _ctypes_util
import os as _os


def choose_gl_backend() -> str:
    """Sets MUJOCO_GL (if unset) before mujoco is imported: egl where libEGL exists, else osmesa; returns it.

    EGL renders headless on the CPU (Mesa's llvmpipe); OSMesa is the pure-software fallback.
    """
    if not _os.environ.get("MUJOCO_GL"):
        if _ctypes_util.find_library("EGL") or not _ctypes_util.find_library("OSMesa"):
            _os.environ["MUJOCO_GL"] = "egl"
        else:
            _os.environ["MUJOCO_GL"] = "osmesa"
    return _os.environ["MUJOCO_GL"]


choose_gl_backend()

from .engine import ENCODER_RESOLUTION, MujocoRobot  # noqa: E402,F401
from .lifting import pitch_targets, planar_wheels  # noqa: E402,F401
from .model import ObjectParams, RobotParams, build_mjcf  # noqa: E402,F401
from .planar_engine import MujocoPlanarEngine  # noqa: E402,F401


def make_engine(cfg, loop, out_dir):
    """The MuJoCo engine of a config: the handcart bench for a 3D config, the planar bench otherwise."""
    if cfg.is_spatial:
        from .handcart import HandcartEngine

        return HandcartEngine(cfg, loop, out_dir)
    return MujocoPlanarEngine(cfg, loop, out_dir)


__all__ = ["MujocoRobot", "RobotParams", "ObjectParams", "build_mjcf", "pitch_targets", "planar_wheels",
           "ENCODER_RESOLUTION", "choose_gl_backend", "make_engine", "MujocoPlanarEngine"]
