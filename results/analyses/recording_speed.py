"""Recording speed: ``record_episode`` as it was (the top-down renderer and GIF writer of an
earlier commit, read with ``git show``) against today's, in one run, on the same episode (APF
planner, same seed). Prints seconds per episode (the fastest of --repeats runs) and the ratios.

Run: .venv/bin/python results/analyses/recording_speed.py [--steps 300] [--baseline-commit 37a3ed2]
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import uav_info_env as uie
from uav_info_env.cli import HelpFormatter

ROOT = Path(__file__).resolve().parents[2]


def load_old_rendering(commit: str):
    """The ``uav_info_env/rendering.py`` of ``commit`` as a module of its own."""
    source = subprocess.run(
        ["git", "show", f"{commit}:uav_info_env/rendering.py"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as file:
        file.write(source)
    spec = importlib.util.spec_from_file_location("rendering_before", file.name)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while it loads
    spec.loader.exec_module(module)
    return module


def play(env, policy, seed: int, steps: int, on_frame=None) -> int:
    observations, _ = env.reset(seed=seed)
    policy.reset(seed=seed)
    if on_frame:
        on_frame()
    done = 0
    while env.agents and done < steps:
        observations, *_ = env.step(policy(observations))
        if on_frame:
            on_frame()
        done += 1
    return done


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--scenario", default="paper_heterogeneous", help="built-in name or TOML path")
    parser.add_argument("--steps", type=int, default=300, help="episode length")
    parser.add_argument("--seed", type=int, default=0, help="episode seed")
    parser.add_argument(
        "--baseline-commit", default="37a3ed2", help="the commit whose rendering.py (and GIF writer) is 'before'"
    )
    parser.add_argument("--out", type=Path, default=Path("out/recording_speed"), help="where the files go")
    parser.add_argument("--repeats", type=int, default=3, help="runs per row; the fastest is reported")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    old = load_old_rendering(args.baseline_commit)
    env = uie.parallel_env(args.scenario, max_steps=args.steps)
    policy = uie.APFPolicy(env)
    env._track_paths = True

    def best(run) -> float:
        """The fastest of ``--repeats`` runs (the least disturbed by other jobs)."""
        times = []
        for _ in range(args.repeats):
            started = time.perf_counter()
            run()
            times.append(time.perf_counter() - started)
        return min(times)

    steps = play(env, policy, args.seed, args.steps)
    bare = best(lambda: play(env, policy, args.seed, args.steps))

    def record_before() -> None:
        frames = []
        play(env, policy, args.seed, args.steps, lambda: frames.append(old.render_top_down(env.scene())))
        old.save_animation(frames, args.out / "before.gif", fps=env.metadata["render_fps"])

    before = best(record_before)
    rows = [("episode alone (no recording)", bare), (f"before ({args.baseline_commit}), .gif", before)]
    for suffix in (".gif", ".mp4", ".html", ".npz"):
        path = args.out / f"after{suffix}"
        seconds = best(lambda: uie.record_episode(env, policy, path, max_steps=args.steps, seed=args.seed))  # noqa: B023 (called at once)
        rows.append((f"now, {suffix}", seconds))

    print(
        f"{args.scenario}, APF, seed {args.seed}, {steps} steps ({steps + 1} frames); Python {sys.version.split()[0]}"
    )
    print("| recording | s per episode | before / this |")
    print("|---|---:|---:|")
    for name, seconds in rows:
        print(f"| {name} | {seconds:.2f} | {before / seconds:.1f}x |")


if __name__ == "__main__":
    main()
