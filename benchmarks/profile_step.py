"""Where a batched agent-step's time goes: perf samples of the batch benchmark, by concern.

    .venv/bin/python benchmarks/profile_step.py [--seconds 10] [--case "batch kinematic/1024"] ...

Builds the criterion benchmark ``rust_core/benches/batch.rs`` in the bench profile (release, fat
LTO) with line tables (debug info changes no generated code), runs each ``--case`` under
``perf record`` for ``--seconds`` (criterion's ``--profile-time``: the step in a loop, no
analysis), and attributes every sample to the source file of the innermost inlined function it
falls in. Files are grouped by concern:

- flight: ``flight/`` (the full model's controller, smoother and rigid body, eq. (1); the
  kinematic model, eq. (2)), the world's motion of UAVs and moving obstacles, and libm's
  trigonometry;
- collisions: the body-ball separation tests against obstacles, the ground and each other;
- sensing and occlusion: FOV tests (the cone's closed form), the broad phase, parry's exact
  tests, line-of-sight rays, dwell and discovery;
- Bayes and information: beliefs, eq. (4) updates, information values (eq. (8)-(11));
- observation building: ``observation/`` and the per-UAV views it reads;
- step bookkeeping: stepping, status, rewards, events, budgets, episode totals, resets and the
  batch around the worlds;
- memory (malloc, free, memcpy, memset), threads (rayon, the kernel's scheduling), other.

Needs ``perf`` (Linux) with permission to sample (``perf_event_paranoid`` ≤ 2 for a user).
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# (concern, regex over a source path under rust_core/src or a symbol), first match wins.
CONCERNS = [
    (
        "memory",
        r"\b(malloc|_int_malloc|_int_free|free|cfree|realloc|calloc|__mem(cpy|move|set)\w*|malloc_consolidate|unlink_chunk\S*)$",
    ),
    ("threads", r"rayon|crossbeam|^\[k\]|futex|sched_yield|pthread"),
    (
        "flight",
        r"^flight/|^world/motion\.rs|^world/uavs\.rs|^world/obstacles\.rs|rust_core::flight::|\b(__)?(sin|cos|sincos|atan2|tan|exp|pow|hypot)(_fma)?$",
    ),
    (
        "collisions",
        r"^world/collision\.rs|^world/contact\.rs|^geometry/separation\.rs|^geometry/distance_gradient\.rs|geometry::separation::",
    ),
    (
        "sensing and occlusion",
        r"^world/sensing\.rs|^world/dwell\.rs|^world/discovery\.rs|^geometry/|parry3d|rust_core::geometry::",
    ),
    (
        "Bayes and information",
        r"^info/|^world/beliefs\.rs|^world/knowledge|^world/team_knowledge\.rs|^world/records\.rs|^world/radio\.rs|rust_core::info::|world::beliefs::",
    ),
    ("observation building", r"^observation/|^world/own_view\.rs|^world/current_pose\.rs|rust_core::observation::"),
    ("step bookkeeping", r"^world/|^batch/|^seeding\.rs|rust_core::world::|rust_core::batch::|rand_chacha|rand_core"),
    ("other", r""),
]


def project_files() -> dict[str, str]:
    """Source file name -> path under rust_core/src, for the names only one file has (perf names
    a sample's source file by its name alone)."""
    paths: dict[str, list[str]] = collections.defaultdict(list)
    src = ROOT / "rust_core" / "src"
    for path in src.rglob("*.rs"):
        paths[path.name].append(path.relative_to(src).as_posix())
    return {name: found[0] for name, found in paths.items() if len(found) == 1 and name != "mod.rs"}


def concern_of(source: str, symbol: str, files: dict[str, str]) -> str:
    """A sample's concern: by the project file its instruction came from (inlined code
    included), else (std, nalgebra or a shared file name) by the function it was inlined into."""
    for key in ([files[source]] if source in files else []) + [symbol]:
        for concern, pattern in CONCERNS[:-1]:
            if re.search(pattern, key):
                return concern
    return "other"


def bench_binary(env: dict[str, str]) -> Path:
    """Builds the batch benchmark with line tables and returns its executable."""
    out = subprocess.run(
        ["cargo", "bench", "-p", "rust_core", "--bench", "batch", "--no-run", "--message-format=json"],
        cwd=ROOT,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    for line in out.stdout.splitlines():
        if not line.startswith("{"):
            continue
        message = json.loads(line)
        if (
            message.get("reason") == "compiler-artifact"
            and message.get("executable")
            and message["target"]["name"] == "batch"
        ):
            return Path(message["executable"])
    raise SystemExit("cargo built no batch benchmark")


def profile(binary: Path, case: str, seconds: float) -> collections.Counter[str]:
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "perf.data"
        subprocess.run(
            [
                "perf",
                "record",
                "-F",
                "999",
                "-o",
                str(data),
                "--",
                str(binary),
                "--bench",
                "--profile-time",
                str(seconds),
                f"^{case}$",
            ],
            check=True,
            capture_output=True,
        )
        report = subprocess.run(
            [
                "perf",
                "report",
                "-i",
                str(data),
                "--no-children",
                "--sort",
                "srcfile,sym",
                "--stdio",
                "-q",
                "--percent-limit",
                "0",
            ],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    shares: collections.Counter[str] = collections.Counter()
    files = project_files()
    for line in report.splitlines():
        match = re.match(r"\s*([\d.]+)%\s+(\S*)\s+\[(.)\]\s+(.*?)\s*$", line)
        if not match:
            continue
        share, source, space, symbol = float(match.group(1)), match.group(2), match.group(3), match.group(4)
        if space == "k":
            symbol = "[k] " + symbol
        shares[concern_of(source, symbol, files)] += share
    return shares


def main() -> None:
    from uav_info_env.cli import HelpFormatter

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--seconds", type=float, default=10.0, help="profiled time per case")
    parser.add_argument(
        "--case",
        action="append",
        help="criterion benchmark id (default: kinematic and full at 64 and 1024 worlds)",
    )
    args = parser.parse_args()
    cases = args.case or ["batch kinematic/64", "batch kinematic/1024", "batch full/64", "batch full/1024"]
    env = {**os.environ, "CARGO_PROFILE_BENCH_DEBUG": "line-tables-only"}
    binary = bench_binary(env)
    results = {case: profile(binary, case, args.seconds) for case in cases}
    names = [c for c, _ in CONCERNS]
    print("| concern | " + " | ".join(cases) + " |")
    print("| --- |" + " ---: |" * len(cases))
    for name in names:
        print(f"| {name} | " + " | ".join(f"{results[c][name]:.1f} %" for c in cases) + " |")
    print(f"\nload average {os.getloadavg()[0]:.2f} after the run", file=sys.stderr)


if __name__ == "__main__":
    main()
