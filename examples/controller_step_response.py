"""Geometric-controller step response and circle tracking of the default (Crazyflie 2.x) airframe.

Writes out/controller_step_response.png and out/controller_circle.png and prints the numbers
the README quotes (settling time to 2 cm, overshoot, circle RMS error).

    python examples/controller_step_response.py
"""

import argparse
import math
from pathlib import Path

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("plot", "matplotlib")

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env.cli import HelpFormatter  # noqa: E402

OUT = Path("out")


def step_response(axis: int, seconds: float = 5.0) -> dict:
    quad = uie.Quadrotor()
    quad.reset([0.0, 0.0, 1.0])
    offset = [0.0, 0.0, 0.0, 0.0]
    offset[axis] = 1.0
    traj = quad.step("waypoint", offset, seconds, record=True)
    goal = np.array([0.0, 0.0, 1.0])
    goal[axis] += 1.0
    error = np.linalg.norm(traj["position"] - goal, axis=1)
    outside = traj["time"][error > 0.02]
    traj["settling"] = float(outside[-1]) if outside.size else 0.0
    traj["overshoot"] = float(max(0.0, (traj["position"][:, axis] - goal[axis]).max()))
    traj["start"] = 1.0 if axis == 2 else 0.0
    return traj


def circle(radius: float = 1.0, speed: float = 1.0, seconds: float = 14.0, period: float = 0.02):
    """Velocity commands along the circle's tangent plus a proportional pull onto it, issued
    every `period` seconds (what a high-level policy would do through the smoother)."""
    quad = uie.Quadrotor()
    omega = speed / radius
    quad.reset([radius, 0.0, 1.0])
    times, positions, targets = [], [], []
    for k in range(int(seconds / period)):
        t = k * period
        target = np.array([radius * math.cos(omega * t), radius * math.sin(omega * t), 1.0])
        # Lead the tangent by the smoother's velocity-mode lag 3/ω_s (ω_s = 4 rad/s).
        lead = t + 0.75
        tangent = speed * np.array([-math.sin(omega * lead), math.cos(omega * lead), 0.0])
        pull = 2.0 * (target - quad.state["position"])
        quad.step("velocity", [*(tangent + pull), 0.0], period)
        times.append(t + period)
        positions.append(quad.state["position"])
        targets.append([radius * math.cos(omega * (t + period)), radius * math.sin(omega * (t + period)), 1.0])
    times, positions, targets = np.array(times), np.array(positions), np.array(targets)
    radial = np.linalg.norm(positions[:, :2], axis=1) - radius
    steady = times >= 4.0
    return positions, targets, float(np.sqrt(np.mean(radial[steady] ** 2)))


def main() -> None:
    # No options: --help prints what the script does and writes.
    argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter).parse_args()
    OUT.mkdir(exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for axis, name in enumerate("xyz"):
        traj = step_response(axis)
        print(
            f"1 m step in {name}: settling (2 cm) {traj['settling']:.2f} s, overshoot {traj['overshoot'] * 1e3:.2f} mm"
        )
        axes[0].plot(traj["time"], traj["position"][:, axis] - traj["start"], label=f"{name}")
        axes[0].plot(traj["time"], traj["reference_position"][:, axis] - traj["start"], "k:", lw=0.8)
        axes[1].plot(traj["time"], traj["thrust"], label=f"{name} step")
    axes[0].set(xlabel="time (s)", ylabel="displacement (m)", title="1 m steps (dotted: smoothed reference)")
    axes[0].legend()
    axes[1].axhline(0.6, color="r", ls="--", lw=0.8, label="f_max")
    axes[1].set(xlabel="time (s)", ylabel="thrust (N)", title="collective thrust")
    axes[1].legend()
    fig.tight_layout()
    fig.savefig(OUT / "controller_step_response.png", dpi=120)

    positions, targets, rms = circle()
    print(f"circle r = 1 m at 1 m/s (velocity commands every 20 ms): radial RMS {rms * 1e3:.1f} mm")
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot(targets[:, 0], targets[:, 1], "k--", lw=1, label="circle")
    ax.plot(positions[:, 0], positions[:, 1], lw=1.2, label="flown")
    ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal", title=f"radial RMS {rms * 1e3:.1f} mm")
    ax.legend()
    fig.tight_layout()
    fig.savefig(OUT / "controller_circle.png", dpi=120)
    print(f"wrote {OUT / 'controller_step_response.png'} and {OUT / 'controller_circle.png'}")


if __name__ == "__main__":
    main()
