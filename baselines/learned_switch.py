"""The learned switch rule's training: the look-ahead's scored choices as data, a small network
fitted to their rollout gains, and the rule's parameters written for the board.

``collect`` plays the look-ahead planner (``lookahead`` with the config's `LookaheadParams`) on
suite entries at episode seeds the board does not play, recording every choice it scores by
rollouts (``GridBaselineTeam.record_choices``): the features of the informative greedy's goal and
of the candidate (``rust_core::policies::goal_features``) and the candidate's mean rollout gain
over the greedy's goal with its standard error. Entries marked held-out are refused, so that they
stay held out. An episode stops once its team has flown the entry's distance budget (nothing
after it counts, and the planner acts as the greedy from there). One ``.npz`` per (entry, seed)
in ``--out``, written as each episode ends, so an interrupted run keeps what it has.

``fit`` reads those files, splits them by episode (every fifth episode for validation), fits a
one-hidden-layer tanh network to the gains (Huber loss, AdamW; torch), and writes the rule's
`LearnedSwitchParams` as JSON (``candidates``, ``margin``, ``network``): the file the board plays
as ``learned_switch[params=PATH]``. The margin is chosen on the validation episodes: the one of
a fixed grid whose switches have the highest summed true gain. This is supervised regression, not
an RL algorithm: no RL library has a part for it.

    python -m baselines.learned_switch collect --config baselines/configs/learned_switch.toml --out out/switch_data
    python -m baselines.learned_switch fit --data out/switch_data --out results/checkpoints/learned_switch.json
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from baselines.checkpoints import write_atomically
from baselines.script_options import Float, Int, read_config
from uav_info_env import UavInfoError, _core
from uav_info_env.suite import entry_budgets, layout_seed, load_suite, parse_seeds, scenario_of

FEATURES = 16
# Candidate margins (bits) the validation chooses among.
MARGINS = (0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0)
# The validation choices of the highest predicted gains whose true gains the report sums.
TOP = (10, 30, 100, 300)


def _episode(entry: dict[str, Any], seed: int, params: dict[str, Any], out: Path) -> tuple[str, int, int, float]:
    """Plays one recorded episode; returns (entry, seed, choices recorded, CPU seconds)."""
    started = time.process_time()
    budget, _ = entry_budgets(entry)
    scenario = scenario_of(entry, layout_seed(entry, seed)).replace({"max_steps": int(entry["max_steps"])})
    world = _core.World(scenario)
    world.reset(seed)
    team = _core.GridBaselineTeam("lookahead", world.num_uavs, seed, dict(params, distance_budget=budget))
    team.reset(seed)
    team.record_choices(True)
    flown, limit, done = 0.0, budget * world.num_uavs, False
    parts: list[dict[str, np.ndarray]] = []
    while not done and flown <= limit:
        actions = team.act(world)
        parts.append(team.take_choices())
        result = world.step(actions)
        flown += float(np.sum(result["distance_flown"]))
        done = result["terminated"] or result["truncated"]
    data = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]} if parts else {}
    path = out / f"{entry['name']}__{seed}.npz"
    write_atomically(path, lambda f: np.savez_compressed(f, **data), "wb")
    return entry["name"], seed, len(data.get("gain", ())), time.process_time() - started


CONFIG_KEYS = {"suite", "entries", "seeds", "lookahead"}


def _jobs(config: dict[str, Any]) -> tuple[list[dict[str, Any]], list[int], dict[str, Any]]:
    """The config's entries, seeds and look-ahead fields, checked; raises ValueError (or the
    package's errors) with a one-line reason naming the key at fault."""
    unknown = sorted(set(config) - CONFIG_KEYS)
    if unknown:
        raise ValueError(f"config: unknown keys {unknown} (known: {sorted(CONFIG_KEYS)})")
    suite = load_suite(config.get("suite", "v2"))
    by_name = {e["name"]: e for e in suite["entries"]}
    names = config.get("entries", [n for n, e in by_name.items() if not e.get("held_out")])
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names) or not names:
        raise ValueError("entries: expected a non-empty list of entry names")
    missing = [n for n in names if n not in by_name]
    if missing:
        raise ValueError(f"entries: no such entry {missing} in the suite")
    held = [n for n in names if by_name[n].get("held_out")]
    if held:
        raise ValueError(f"entries: {held} are held out; they are never trained on")
    seeds = sorted(parse_seeds(str(config.get("seeds", "100-107"))))
    if min(seeds) < 20:
        raise ValueError("seeds: the board plays seeds 0-19; collect at 20 and above")
    params = config.get("lookahead", {})
    if not isinstance(params, dict):
        raise ValueError("lookahead: expected a table of LookaheadParams fields")
    _core.GridBaselineTeam("lookahead", 1, 0, params)  # the engine's own checks, before any work
    return [by_name[n] for n in names], seeds, dict(params)


def collect(args: argparse.Namespace) -> int:
    config = read_config(args.parser, Path(args.config)) if args.config else {}
    try:
        entries, seeds, params = _jobs(config)
    except (ValueError, UavInfoError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(e, s) for s in seeds for e in entries if not (out / f"{e['name']}__{s}.npz").exists()]
    print(f"{len(jobs)} episodes to play ({len(entries)} entries x {len(seeds)} seeds, done ones skipped)", flush=True)
    with ProcessPoolExecutor(args.workers, mp_context=get_context("spawn")) as pool:
        futures = [pool.submit(_episode, entry, seed, params, out) for entry, seed in jobs]
        for future in futures:
            name, seed, count, cpu = future.result()
            print(f"{name} seed {seed}: {count} choices, {cpu:.0f} s CPU", flush=True)
    return 0


def load(folder: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Every recorded choice in ``folder``: features (n, 16), gains (n,), episode ids (n,); None
    when there is none."""
    features, gains, episodes = [], [], []
    for k, path in enumerate(sorted(folder.glob("*.npz"))):
        with np.load(path) as data:
            if "gain" not in data or len(data["gain"]) == 0:
                continue
            features.append(data["features"])
            gains.append(data["gain"])
            episodes.append(np.full(len(data["gain"]), k))
    if not features:
        return None
    return np.concatenate(features), np.concatenate(gains), np.concatenate(episodes)


def fit(args: argparse.Namespace) -> int:
    import torch

    torch.manual_seed(args.seed)
    loaded = load(Path(args.data))
    if loaded is None:
        print(f"error: data: no recorded choices in {args.data}", file=sys.stderr)
        return 2
    x, y, episode = loaded
    validation = episode % 5 == 4
    if validation.all() or not validation.any():
        print("error: data: fit needs choices from at least five episodes (every fifth validates)", file=sys.stderr)
        return 2
    mean = x[~validation].mean(axis=0)
    scale = 1.0 / np.maximum(x[~validation].std(axis=0), 1e-6)
    xs = torch.tensor((x - mean) * scale, dtype=torch.float64)
    ys = torch.tensor(y, dtype=torch.float64)
    train, val = torch.tensor(~validation), torch.tensor(validation)
    model = torch.nn.Sequential(
        torch.nn.Linear(FEATURES, args.hidden), torch.nn.Tanh(), torch.nn.Linear(args.hidden, 1)
    ).double()
    optimiser = torch.optim.AdamW(model.parameters(), lr=args.learning_rate, weight_decay=1e-4)
    loss_of = torch.nn.HuberLoss(delta=1.0)
    best = (math.inf, None)
    for _ in range(args.epochs):
        order = torch.randperm(int(train.sum()))
        tx, ty = xs[train][order], ys[train][order]
        for start in range(0, len(tx), args.batch_size):
            optimiser.zero_grad()
            loss = loss_of(model(tx[start : start + args.batch_size]).squeeze(-1), ty[start : start + args.batch_size])
            loss.backward()
            optimiser.step()
        with torch.no_grad():
            val_loss = float(loss_of(model(xs[val]).squeeze(-1), ys[val]))
        if val_loss < best[0]:
            best = (val_loss, {k: v.clone() for k, v in model.state_dict().items()})
    model.load_state_dict(best[1])
    with torch.no_grad():
        predicted = model(xs).squeeze(-1).numpy()
    # The margin whose switches gain most on the validation episodes (summed true gain).
    gains = {m: float(y[validation & (predicted > m)].sum()) for m in MARGINS}
    margin = max(MARGINS, key=lambda m: gains[m])
    ranked = np.argsort(-predicted[validation])
    top = {q: float(y[validation][ranked[:q]].sum()) for q in TOP if q <= int(validation.sum())}
    report = {
        "choices": len(y),
        "episodes": int(episode.max()) + 1,
        "validation_choices": int(validation.sum()),
        "mean_gain_bits": float(y.mean()),
        "share_positive": float(np.mean(y > 0)),
        "validation_huber": best[0],
        "validation_huber_predicting_zero": float(loss_of(torch.zeros(int(val.sum()), dtype=torch.float64), ys[val])),
        "margin": margin,
        "validation_switches": int((validation & (predicted > margin)).sum()),
        "validation_gain_of_switches_bits": {str(m): g for m, g in gains.items()},
        "validation_gain_of_top_predictions_bits": {str(q): g for q, g in top.items()},
        "validation_gain_of_the_rollouts_own_switches_bits": float(y[validation & (y > 0)].sum()),
    }
    print(json.dumps(report, indent=1))
    weights = model.state_dict()
    params = {
        "candidates": args.candidates,
        "margin": margin,
        "network": {
            "input_mean": mean.tolist(),
            "input_scale": scale.tolist(),
            "hidden_weights": weights["0.weight"].tolist(),
            "hidden_bias": weights["0.bias"].tolist(),
            "output_weights": weights["2.weight"][0].tolist(),
            "output_bias": float(weights["2.bias"][0]),
        },
    }
    _core.GridBaselineTeam("learned_switch", 1, 0, params)  # the engine accepts what is written
    write_atomically(Path(args.out), lambda f: json.dump(params, f, indent=1), "w")
    if args.report:
        write_atomically(Path(args.report), lambda f: json.dump(report, f, indent=1), "w")
    print(f"wrote {args.out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    c = commands.add_parser("collect", help="record the look-ahead's scored choices")
    c.add_argument("--config", help="TOML: suite, entries, seeds, [lookahead] fields")
    c.add_argument("--out", required=True, help="folder of the per-episode .npz files")
    c.add_argument("--workers", type=Int(1, 64), default=2)
    f = commands.add_parser("fit", help="fit the gain network and write the rule's parameters")
    f.add_argument("--data", required=True, help="the folder collect wrote")
    f.add_argument("--out", required=True, help="the JSON file of LearnedSwitchParams fields")
    f.add_argument("--report", help="a JSON file for the fit's validation figures")
    f.add_argument("--candidates", type=Int(1, 32), default=3, help="as the data was collected with")
    f.add_argument("--hidden", type=Int(1, 1024), default=32)
    f.add_argument("--epochs", type=Int(1, 100_000), default=300)
    f.add_argument("--batch-size", type=Int(1, 1 << 20), default=512)
    f.add_argument("--learning-rate", type=Float(0.0, 1.0, open_low=True), default=3e-3)
    f.add_argument("--seed", type=Int(0, 2**63 - 1), default=0)
    args = parser.parse_args(argv)
    args.parser = parser
    return collect(args) if args.command == "collect" else fit(args)


if __name__ == "__main__":
    raise SystemExit(main())
