"""The handcart of Section VI-B on MuJoCo: the n = 15 robot with raised head and tail pushes a cart by its handle.

    snakecpp simulate examples/handcart_mujoco.toml --out runs/handcart-mj      # log.csv, summary.json, mujoco.json

By role: ``cart`` (the cart and the forks: parameters and MJCF), ``lift`` (the middle wheels' lift), ``bench`` (the
robot and the cart in MuJoCo: servos, 6-DOF mocap, sensing), ``engine`` (the bench behind the C++ loop, and the run's
numbers), ``plots`` (Fig. 8-like panels). docs/handcart_mujoco.md has the model and the measurements.
"""
from .bench import HandcartBench  # noqa: F401
from .cart import CartParams, cart_params  # noqa: F401
from .engine import HandcartEngine, extra_columns, summarize_handcart  # noqa: F401
from .lift import middle_lift  # noqa: F401
from .plots import plot_handcart  # noqa: F401
