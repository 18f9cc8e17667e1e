"""Hardware in the loop: the real, unchanged ``snake-controller`` binary on a MuJoCo robot (``snakecpp hil``).

    snakecpp hil examples/tracking.toml --out runs/hil [--seed N] [--duration S] [--real-time]

This process is the plant. It owns three things, and the binary sees only what a lab's robot would show it:

* emulated servos on a pseudo-terminal (``snakecpp.dynamixel.Emulator``), which the binary drives over Protocol 2.0
  with ``--port``. Their goal velocities (yaw) and goal positions (pitch) drive MuJoCo's actuators, through the servo
  model (Velocity Limit, torque, Bus Watchdog; the pitch set-points move at the servos' Profile Velocity); Present
  Position and Present Velocity read back MuJoCo's joint angles, quantised to the servo's 4096 counts per turn;
* a NatNet server (``snakecpp._core.natnet.StreamServer``) streaming the head (rigid body ``head``, id 1) and the
  second control point (``tail``, id 2) of the same MuJoCo robot, with the ``[mocap]`` rate, noise and latency of
  ``snakecpp simulate --engine mujoco``; the latency is in the frames' stamps, as Motive reports it;
* the MuJoCo robot itself (:class:`snakecpp.mujoco.MujocoRobot`).

Timing
------
Lock-step (the default): the physics advances by exactly one control period ``[control] dt`` for every Sync Write the
binary sends (one per cycle: the homing cycles, the experiment's, and the safe stop's), and the servos' clock (their
Bus Watchdog) is that same virtual time. Behind every Sync Write the emulator closes a gate
(``Emulator.gate_on_sync_write``): the binary's next instruction waits until the plant has stepped, so the read of
cycle k+1 sees the physics after cycle k's command, whatever the machine's load. The binary runs on the wall clock as
on a robot, and a read that had to wait (a cycle whose compute left the plant less than its step time before the next
deadline) counts in ``plant.reads_waited``: the bus time of that cycle grew by the wait. The plant's step time is
``plant.step_wall_s``.

``--real-time``: the physics runs on the wall clock in chunks of ``REAL_TIME_CHUNK`` seconds, with whatever goals
the servos hold, and the servos' clock is the wall clock. Commands then act up to one chunk late and the bus timing is
as free as a robot's; a physics slower than the wall clock falls behind (``plant.behind_s``).

Layout of ``--out DIR``: ``controller/`` holds the binary's config.toml (the given config, with the HIL's [mocap] and
[bus] keys), log.csv, controller.json, faults.csv and its stdout/stderr; ``plant/log.csv`` the true poses of both
control points per Sync Write; ``summary.json`` the plant side's verdict (``max_true_position_error_after_settle``: the
reference the binary logged against the physics' poses, as the MuJoCo campaigns judge a run).
"""
from __future__ import annotations

import json
import math
import subprocess
import time
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from . import _core
from .experiment import Progress, load_config
from .logs import Log, read_log, summarize, write_summary

__all__ = ["run_hil", "plant_columns", "REAL_TIME_CHUNK", "HIL_BAUD"]

#: Physics chunk of ``--real-time`` [s].
REAL_TIME_CHUNK = 0.005
#: Bus rate of the emulated servos (a pseudo-terminal carries any; the replies are paced at it).
HIL_BAUD = 4_000_000
#: The binary's reply allowance on the emulated bus [s]: the servos are a thread of another process on the same
#: computer, whose replies a loaded machine delays by several ms ([bus] emulator_latency_allowance says why), and in
#: lock-step a read also waits for the plant's step (10-15 ms, more when the machine is busy).
HIL_LATENCY_ALLOWANCE = 0.2
#: The binary's [bus] max_missed in lock-step: its largest value (see run_hil).
LOCKSTEP_MAX_MISSED = 1000000


def plant_columns(n: int) -> list[str]:
    """plant/log.csv: physics time, the Sync Write's index, the true poses of both control points, the age of the
    mocap sample on the stream, the true yaw angles, each wheel's lowest tyre point above the floor [m]."""
    return (["t", "sync_write", "x_true", "y_true", "theta_true", "x_k_true", "y_k_true", "theta_k_true",
             "mocap_age"] + [f"phi_true_{i}" for i in range(n)] + [f"clearance_{i}" for i in range(n)])


def _toml_value(v: Any) -> str:
    from .campaign.plan import _toml_value as value

    return value(v)


def _override_tables(overrides: Optional[Mapping[str, Any] | Sequence[str]]) -> dict[str, dict[str, str]]:
    """``{"section": {"key": "TOML text"}}`` of simulate-style overrides ({"a.b": value} or ["a.b=TOML"])."""
    tables: dict[str, dict[str, str]] = {}
    if not overrides:
        return tables
    items = overrides.items() if isinstance(overrides, Mapping) else []
    pairs = [(k, _toml_value(v)) for k, v in items]
    if not isinstance(overrides, Mapping):
        for s in overrides:
            if "=" not in s:
                raise ValueError(f"override {s!r}: need SECTION.KEY=VALUE")
            k, v = s.split("=", 1)
            pairs.append((k.strip(), v.strip()))
    for dotted, text in pairs:
        if "." not in dotted:
            raise ValueError(f"override {dotted!r}: need SECTION.KEY")
        section, key = dotted.rsplit(".", 1)
        tables.setdefault(section, {})[key] = text
    return tables


def controller_config(base: Path, tables: dict[str, dict[str, str]]) -> str:
    """The binary's config: ``include`` of the given one, the overrides, and the HIL's own keys on top."""
    lines = [f"include = [{json.dumps(str(base.resolve()))}]"]
    for section in sorted(tables):
        lines += ["", f"[{section}]"] + [f"{k} = {v}" for k, v in tables[section].items()]
    return "\n".join(lines) + "\n"


def _program(name: str) -> str:
    from .natnet_serve import program

    return program(name)


class _Plant:
    """The MuJoCo robot behind the servos and the NatNet stream (see the module docstring)."""

    def __init__(self, cfg, real_time: bool) -> None:
        from .mujoco import MujocoRobot
        from .mujoco.config import robot_params, sensing_options

        self.cfg = cfg
        self.n = n = cfg.n
        self.map = _core.firmware.JointMap(cfg)
        self.yaw_slots = [self.map.yaw_index(i) for i in range(n)]
        self.pitch_slots = [self.map.pitch_index(i) for i in range(n - 1)]
        self.ids = list(self.map.ids)
        self.wheel = cfg.wheel
        self.robot = MujocoRobot(robot_params(cfg), **sensing_options(cfg))
        self.robot.reset(np.asarray(cfg.initial_head, dtype=float), np.asarray(cfg.initial_phi, dtype=float),
                         settle=cfg.engine.settle)
        self.robot.set_pitch_goal(np.zeros(n - 1))  # the servos command the pitch joints from now on
        self.emu = _core.dynamixel.Emulator(ids=self.ids, baud=HIL_BAUD, virtual_time=not real_time, return_delay=0)
        self.emu.gate_on_sync_write(not real_time)  # lock-step: nothing after a cycle's write before the step
        self.server = _core.natnet.StreamServer(server="127.0.0.1", command_port=0, application="snakecpp hil")
        self._write_outputs()

    # -------------------------------------------------------------------------------------------- servos <-> physics
    def _write_outputs(self) -> None:
        """Present Position / Velocity of every servo from the physics' joint angles (the servo quantises them)."""
        r = self.robot
        q_yaw, v_yaw = r.true_yaw_angles(), r.yaw_velocities()
        q_pitch, v_pitch = r.pitch_angles(), r.data.qvel[r.pitch_dof]
        for i, s in enumerate(self.yaw_slots):
            self.emu.set_output(self.ids[s], self.map.servo_angle(s, q_yaw[i]), self.map.direction(s) * v_yaw[i])
        for i, s in enumerate(self.pitch_slots):
            self.emu.set_output(self.ids[s], self.map.servo_angle(s, q_pitch[i]), self.map.direction(s) * v_pitch[i])

    def _apply_goals(self) -> None:
        """The servos' outputs as commands: a yaw servo's velocity (its goal within its Velocity Limit; 0 with the
        torque off or its watchdog expired), a pitch servo's Goal Position."""
        states = {st.id: st for st in self.emu.states()}
        u = np.array([self.map.direction(s) * states[self.ids[s]].velocity_rad_s for s in self.yaw_slots])
        pitch = np.array([self.map.angle(s, states[self.ids[s]].goal_position) for s in self.pitch_slots])
        # The pitch servos' position profile: their set-point moves to the goal at Profile Velocity (0: at the
        # Velocity Limit), as [bus] pitch_speed sets it at start.
        first = states[self.ids[self.pitch_slots[0]]]
        profile = first.profile_velocity if first.profile_velocity > 0 else first.velocity_limit
        self.robot.pitch_rate = _core.dynamixel.velocity_to_rad_s(profile) if profile > 0 else 0.0
        self.robot.set_yaw_velocity(u)
        self.robot.set_pitch_goal(pitch)

    def step(self, dt: float, servo_clock: bool) -> None:
        """One chunk of physics under the servos' current goals; ``servo_clock``: advance the servos' virtual clock."""
        if servo_clock:
            self.emu.advance(dt)
        self._apply_goals()
        self.robot.step(dt)
        self._write_outputs()

    # ------------------------------------------------------------------------------------------------- the stream
    def poses(self) -> tuple[np.ndarray, np.ndarray]:
        """True (head tip, second control point) floor poses now."""
        return self.robot.true_head(), self.robot.wheel_poses()[self.wheel]

    def publish(self) -> None:
        """One NatNet frame: the mocap sample the controller would read now, and the true second point."""
        head = self.robot.mocap_head()
        tail = self.robot.wheel_poses()[self.wheel]
        self.server.send_floor_poses(head.tolist(), tail.tolist(), age=min(self.robot.mocap_age(), 10.0))

    def close(self) -> None:
        self.emu.stop()


def _row(plant: _Plant, index: int) -> str:
    head, point = plant.poses()
    r = plant.robot
    vals = [r.time, index, *head, *point, r.mocap_age(), *r.true_yaw_angles(), *r.wheel_heights()]
    return ",".join(f"{v:.9g}" if isinstance(v, float) else str(v) for v in vals) + "\n"


def _align(ctl: Log, plant_phi: np.ndarray, first_guess: int) -> tuple[int, float]:
    """The plant row of the binary's first logged cycle: the offset near `first_guess` whose joint angles match the
    binary's readings best over the run; returns (offset, largest |difference| [rad] there)."""
    m = len(ctl)
    best = (first_guess, math.inf)
    for off in range(max(0, first_guess - 3), first_guess + 4):
        k = min(m, len(plant_phi) - off)
        if k <= 0:
            continue
        err = float(np.max(np.abs(plant_phi[off:off + k] - ctl.phi[:k])))
        if err < best[1]:
            best = (off, err)
    return best


def run_hil(config: str | Path, out: str | Path, *, seed: Optional[int] = None, duration: Optional[float] = None,
            real_time: bool = False, progress: bool = True,
            overrides: Optional[Mapping[str, Any] | Sequence[str]] = None, controller: Optional[str] = None) -> dict:
    """Runs ``snake-controller`` on the MuJoCo plant (see the module docstring); returns the summary.

    ``seed``: the mocap noise seed ([mocap] seed); ``duration``: [control] duration [s]; ``overrides`` as for
    :func:`snakecpp.simulate`; ``controller``: the binary (default: the installed ``snake-controller``).
    Raises ValueError for a bad config or argument, RuntimeError when the binary cannot start.
    """
    config = Path(config)
    if not config.is_file():
        raise FileNotFoundError(f"config file not found: {config}")
    tables = _override_tables(overrides)
    if seed is not None:
        if not (isinstance(seed, int) and 0 <= seed <= 2147483647):
            raise ValueError(f"--seed = {seed!r} is out of range: need an integer 0..2147483647")
        tables.setdefault("mocap", {})["seed"] = str(seed)
    if duration is not None:
        if not (math.isfinite(duration) and duration > 0):
            raise ValueError(f"--duration = {duration!r} is out of range: need a number > 0 [s]")
        tables.setdefault("control", {})["duration"] = repr(float(duration))
    plant_overrides = [f"{s}.{k}={v}" for s, kv in tables.items() for k, v in kv.items()]
    cfg = load_config(config, plant_overrides)
    if cfg.is_spatial:
        raise ValueError(f"{config}: hil runs the planar robot (snake-controller has no 3D loop); this is a "
                         "[spatial] config")
    if cfg.object.present:
        raise ValueError(f"{config}: hil does not model an [object] yet; run it with `snakecpp simulate --engine "
                         "mujoco`")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: exists and is not a directory")
    ctl_dir, plant_dir = out / "controller", out / "plant"
    ctl_dir.mkdir(parents=True, exist_ok=True)
    plant_dir.mkdir(parents=True, exist_ok=True)
    exe = controller or _program("snake-controller")

    plant = _Plant(cfg, real_time)
    try:
        ctl_tables = {k: dict(v) for k, v in tables.items()}
        ctl_tables.setdefault("mocap", {}).update({
            "source": '"natnet"', "server": '"127.0.0.1"', "local_interface": '"127.0.0.1"',
            "command_port": str(plant.server.command_port), "multicast": "false",
            "latency": "0.0"})  # the plant delays the stream; the binary measures it
        bus = ctl_tables.setdefault("bus", {})
        bus["latency_allowance"] = repr(HIL_LATENCY_ALLOWANCE)
        if not real_time:
            # In lock-step the plant, not the wall clock, paces the physics: a late cycle changes nothing the run
            # measures, so missed deadlines are counted (controller.json) but do not stop it, unless --set asks.
            bus.setdefault("max_missed", str(LOCKSTEP_MAX_MISSED))
        ctl_config = ctl_dir / "config.toml"
        ctl_config.write_text(controller_config(config, ctl_tables))
        cmd = [exe, "--config", str(ctl_config), "--port", plant.emu.port, "--baud", str(HIL_BAUD),
               "--out", str(ctl_dir), "--quiet"]
        with open(ctl_dir / "stdout.txt", "w") as so, open(ctl_dir / "stderr.txt", "w") as se, \
                open(plant_dir / "log.csv", "w", buffering=1) as plog:
            plog.write(",".join(plant_columns(cfg.n)) + "\n")
            proc = subprocess.Popen(cmd, stdout=so, stderr=se)
            try:
                stats = _serve(plant, proc, plog, cfg, real_time, progress)
            except BaseException:  # the plant failed (or Ctrl-C): the binary stops safely on its SIGTERM
                if proc.poll() is None:
                    proc.terminate()
                    try:
                        proc.wait(timeout=10)
                    except subprocess.TimeoutExpired:
                        proc.kill()
                raise
        code = proc.returncode
    finally:
        plant.close()
    return _summarize(config, out, cfg, code, stats, real_time)


def _serve(plant: _Plant, proc: subprocess.Popen, plog, cfg, real_time: bool, progress: bool) -> dict:
    """The plant's loop until the binary exits; returns its timing counters."""
    dt = cfg.dt
    frame_period = plant.robot.mocap_period
    bar = Progress(f"hil {Path(cfg.source).name}") if progress else None
    # The binary's own exits are bounded ([bus] timeouts, exit 8 on a stale stream, exit 14); this one is for a hang.
    deadline = time.monotonic() + 3 * cfg.duration + 120.0
    seen, step_wall = 0, []
    behind = 0.0
    next_frame = time.monotonic()
    t0 = time.monotonic()
    chunk = min(REAL_TIME_CHUNK, dt)
    chunks = 0
    while proc.poll() is None:
        if time.monotonic() > deadline:
            proc.kill()
            proc.wait()
            raise RuntimeError(f"hil: snake-controller ran past {3 * cfg.duration + 120:.0f} s; killed")
        plant.server.serve_commands(0.0)
        if real_time:
            target = t0 + (chunks + 1) * chunk
            while time.monotonic() < target and proc.poll() is None:
                count = plant.emu.wait_sync_writes(seen, max(0.0, min(target - time.monotonic(), 0.001)))
                while seen < count:  # the state the binary read in the cycle it just closed
                    plog.write(_row(plant, seen))
                    seen += 1
                plant.server.serve_commands(0.0)
                if time.monotonic() >= next_frame:
                    plant.publish()
                    next_frame += frame_period
            w0 = time.perf_counter()
            plant.step(chunk, servo_clock=False)
            step_wall.append(time.perf_counter() - w0)
            chunks += 1
            behind = max(behind, time.monotonic() - (t0 + chunks * chunk))
        else:
            count = plant.emu.wait_sync_writes(seen, min(frame_period, 0.005))
            if count > seen:  # one write: the gate behind it holds the next instruction until the step is done
                plog.write(_row(plant, seen))
                w0 = time.perf_counter()
                plant.step(dt, servo_clock=True)
                step_wall.append(time.perf_counter() - w0)
                seen = count
                plant.publish()  # before the gate opens: the cycle that reads the servos next finds this frame
                plant.emu.open_gate()
                next_frame = time.monotonic() + frame_period
            elif time.monotonic() >= next_frame:
                plant.publish()  # between cycles the stream goes on at the camera rate, as Motive's does
                next_frame += frame_period
        if bar and seen:
            bar(min(seen, cfg.steps), cfg.steps)
    if bar:
        bar.close()
    w = np.asarray(step_wall) if step_wall else np.zeros(1)
    return {"sync_writes": seen, "reads_waited": int(plant.emu.stats.gate_waits), "behind_s": float(behind),
            "step_wall_s": {"p50": float(np.percentile(w, 50)), "p99": float(np.percentile(w, 99)),
                            "max": float(w.max())},
            "frames_sent": int(plant.server.frames_sent), "natnet_connects": int(plant.server.connects),
            "physics_time": float(plant.robot.time)}


def _summarize(config: Path, out: Path, cfg, code: int, stats: dict, real_time: bool) -> dict:
    """summary.json: the binary's report, and the errors of its logged reference against the physics' poses."""
    ctl_dir = out / "controller"
    report_path = ctl_dir / "controller.json"
    report = json.loads(report_path.read_text()) if report_path.is_file() else {}
    # A run the binary stopped early is judged on the steps it did; `completed` (and controller_exit) say whether it
    # ran them all, so that a campaign's [criteria] can ask for it (bench/campaigns/hil_mujoco.toml does).
    summary: dict[str, Any] = {"engine": "hil", "timing": "real-time" if real_time else "lock-step",
                               "controller_exit": code, "controller_cause": report.get("cause"),
                               "controller_message": report.get("message"),
                               "completed": 1 if code == 0 and report.get("steps_done") == cfg.steps else 0,
                               "steps_done": report.get("steps_done"), "plant": stats}
    log_path = ctl_dir / "log.csv"
    if log_path.is_file():
        ctl = read_log(log_path)
        plant_log = np.genfromtxt(out / "plant" / "log.csv", delimiter=",", names=True, ndmin=1)
        homing = report.get("homing", {})
        guess = int(homing.get("steps", 0)) if homing.get("enabled") else 0
        cols = {c: ctl[c] for c in ctl.columns}
        if len(ctl) and len(plant_log):
            plant_phi = np.column_stack([np.asarray(plant_log[f"phi_true_{i}"], dtype=float) for i in range(cfg.n)])
            off, mismatch = _align(ctl, plant_phi, guess)
            m = min(len(ctl), len(plant_log) - off)
            cols = {c: v[:m] for c, v in cols.items()}
            for c in ("x_true", "y_true", "theta_true", "x_k_true", "y_k_true", "theta_k_true"):
                cols[c] = np.asarray(plant_log[c][off:off + m], dtype=float)
            summary["alignment"] = {"first_plant_row": off, "max_joint_mismatch_rad": mismatch,
                                    "homing_steps": guess}
        merged = Log(cols, ctl.n, ctl.wheels)
        summary.update(summarize(merged, joint_limit=cfg.joint_limit, dt=cfg.dt))
    summary["steps_planned"] = cfg.steps
    summary["config"] = str(config)
    summary["link_length"] = cfg.link_length
    summary["version"] = _core.__version__
    summary["resolved_config"] = cfg.to_toml()
    write_summary(summary, out / "summary.json")
    return summary
