"""Where a batched agent-step's time goes: perf samples of the batch benchmark, by concern.

    .venv/bin/python benchmarks/profile_step.py [--seconds 10] [--case "batch kinematic/1024"] ...

Builds the criterion benchmark ``rust_core/benches/batch.rs`` in the bench profile (release, fat
LTO) with line tables (debug info changes no generated code), runs each ``--case`` under
``perf record`` for ``--seconds`` (criterion's ``--profile-time``: the step in a loop, no
analysis), and attributes every sample to a stage of the step by the inline chain of its instruction
(``addr2line -i``): the outermost function of the engine around it other than the step's own
loops, so that a geometry query inlined into the observation counts as observation building.
Calls that are not inlined count where they are defined (a parry query under sensing, libm's
trigonometry under flight). The stages:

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

from baselines.script_options import Float

ROOT = Path(__file__).resolve().parent.parent
# The batch benchmark's ids (rust_core/benches/batch.rs).
CASES = [f"batch {model}/{n}" for model in ("kinematic", "full") for n in (1, 64, 1024)]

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


# The loops that run the stages (their own instructions are step bookkeeping).
CONTAINERS = r"^batch/|^world/stepping\.rs$|^world/state\.rs$"


def concern_of(key: str) -> str:
    """The concern of a source path under rust_core/src, or of a symbol."""
    for concern, pattern in CONCERNS[:-1]:
        if re.search(pattern, key):
            return concern
    return "other"


def inline_chains(binary: Path, addresses: list[int]) -> dict[int, list[tuple[str, str]]]:
    """Address -> its inline chain as (function, source file), innermost first (addr2line -i)."""
    out = subprocess.run(
        ["addr2line", "-a", "-i", "-f", "-C", "-e", str(binary)],
        input="\n".join(f"{a:#x}" for a in addresses),
        capture_output=True,
        text=True,
        check=True,
    ).stdout.splitlines()
    chains: dict[int, list[tuple[str, str]]] = {}
    current: list[tuple[str, str]] = []
    function = ""
    for line in out:
        if re.fullmatch(r"0x[0-9a-f]+", line):
            current = chains.setdefault(int(line, 16), [])
        elif re.search(r":(\d+|\?)( \(discriminator \d+\))?$", line):
            current.append((function, line.rsplit(":", 1)[0]))
        else:
            function = line
    return chains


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
        script = subprocess.run(
            ["perf", "script", "-i", str(data), "-F", "ip,sym,dso", "--show-mmap-events"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    # Where the benchmark's code was mapped: a sample's address in the executable is
    # ip - start + file offset + (the segment's address - its file offset).
    segment = subprocess.run(["readelf", "-lW", str(binary)], capture_output=True, text=True, check=True).stdout
    shift = next(
        int(f[2], 16) - int(f[1], 16)
        for f in (line.split() for line in segment.splitlines())
        if f[:1] == ["LOAD"] and "E" in f[-2:-1]
    )
    mapped = re.search(r"\[(0x[0-9a-f]+)\((0x[0-9a-f]+)\) @ (0x[0-9a-f]+|0) .*r-xp " + re.escape(str(binary)), script)
    if not mapped:
        raise SystemExit("perf recorded no mapping of the benchmark")
    start, pgoff = int(mapped.group(1), 16), int(mapped.group(3), 16)
    ours: collections.Counter[int] = collections.Counter()
    elsewhere: collections.Counter[str] = collections.Counter()
    for line in script.splitlines():
        fields = line.split()
        if len(fields) < 2 or "PERF_RECORD" in line:
            continue
        ip, dso = fields[0], fields[-1]
        if dso.strip("()") == str(binary):
            ours[int(ip, 16) - start + pgoff + shift] += 1
        else:
            elsewhere[(" ".join(fields[1:-1]) or "?") + " " + dso] += 1
    chains = inline_chains(binary, sorted(ours))
    src = str(ROOT / "rust_core" / "src") + "/"
    shares: collections.Counter[str] = collections.Counter()
    for address, count in ours.items():
        chain = chains.get(address, [])
        project = [file[len(src) :] for _, file in chain if file.startswith(src)]
        # The stage an instruction serves is the outermost project function around it that is
        # not the step's own loop; code of no project file (the libm crate, a parry query not
        # inlined, criterion) goes by its function's name.
        stages = [file for file in reversed(project) if not re.search(CONTAINERS, file)]
        key = stages[0] if stages else (project[0] if project else (chain[-1][0] if chain else ""))
        shares[concern_of(key)] += count
    for symbol, count in elsewhere.items():
        shares[concern_of(("[k] " if "kernel" in symbol else "") + symbol.split()[0])] += count
    total = sum(shares.values()) or 1
    for concern in shares:
        shares[concern] *= 100.0 / total
    return shares


def main() -> None:
    from uav_info_env.cli import HelpFormatter

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument(
        "--seconds", type=Float(0.0, 3600.0, open_low=True), default=10.0, help="profiled time per case"
    )
    parser.add_argument(
        "--case",
        action="append",
        choices=CASES,
        help="criterion benchmark id (default: kinematic and full at 64 and 1024 worlds)",
    )
    args = parser.parse_args()
    cases = args.case or [case for case in CASES if not case.endswith("/1")]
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
