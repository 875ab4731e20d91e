"""The paper's information values (Sec. V) and its Figs. 5 and 6, from the Rust engine.

Prints V = I(X; Z) (eq. (7)) for the wide and precise sensors under every discretisation
convention next to the paper's numbers, then writes
  out/fig5_expected_entropy.png  - expected posterior entropy per true class, uniform prior
  out/fig6_belief_after_reading.png - the belief after one wide reading of 15 (truth 19)

Run: .venv/bin/python examples/information_values.py   (or `make demo`)
"""

from __future__ import annotations

import argparse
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
K = 256


def value_table() -> list[tuple[str, float, str]]:
    prior = uie.Belief(num_classes=K)
    rows = [
        ("wide gaussian(sigma=5)", prior.information_value(uie.SensorModel.gaussian(5.0)), "3.6741"),
    ]
    for outside, paper in (("confined", "0.3591"), ("uniform", "-"), ("symbol", "-")):
        sensor = uie.SensorModel.range_limited(5, 25, 0.1, outside=outside)
        rows.append((f"precise range_limited(5, 25, 0.1, {outside})", prior.information_value(sensor), paper))
    return rows


def main() -> None:
    # No options: --help prints what the script does and writes.
    argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter).parse_args()
    OUT.mkdir(exist_ok=True)
    print(f"Information value V (bits) of one reading, uniform prior over K = {K} classes")
    print(f"{'sensor':<46} {'V (ours)':>9} {'paper':>8}")
    for name, value, paper in value_table():
        print(f"{name:<46} {value:9.4f} {paper:>8}")
    print(f"10 uniform targets hold {10 * uie.Belief(num_classes=K).entropy():.1f} bits (Fig. 4 start)")

    wide = uie.SensorModel.gaussian(5.0)
    precise = uie.SensorModel.range_limited(5, 25, 0.1)
    classes = np.arange(1, K + 1)
    uniform = uie.Belief(num_classes=K)
    in_range = (classes >= 5) & (classes <= 25)

    # Fig. 5 over the whole class domain 1..K: the wide sensor and every precise-sensor variant
    # (what a class outside [5, 25] reads: readings confined to the range, uniform over the whole
    # domain — the paper's "could indifferently read any value, including the ones in the
    # preferred range" — or an explicit out-of-range symbol).
    curves = [("wide, gaussian(σ=5)", wide, "-")]
    for outside, style in (("confined", ":"), ("uniform", "-"), ("symbol", "--")):
        model = uie.SensorModel.range_limited(5, 25, 0.1, outside=outside)
        curves.append((f"precise on [5, 25], {outside}", model, style))
    print("Fig. 5: expected posterior entropy (bits) after one reading, uniform prior")
    print(f"{'sensor':<34} {'in [5, 25]':>10} {'outside':>8} {'classes 30-226':>15}")
    fig, ax = plt.subplots(figsize=(8, 3.8))
    for name, model, style in curves:
        expected = uniform.expected_entropy_per_class(model)
        middle = expected[29:226]
        print(
            f"{name:<34} {expected[in_range].mean():10.3f} {expected[~in_range].mean():8.3f} "
            f"{middle.min():7.3f}-{middle.max():.3f}"
        )
        ax.plot(classes, expected, style, label=name, lw=1.4)
    ax.axvspan(5, 25, color="tab:orange", alpha=0.12, label="precise range [5, 25]")
    ax.set(xlabel="true class x", ylabel="expected posterior entropy (bits)", xlim=(1, K), ylim=(-0.2, 8.2))
    ax.set_title("Fig. 5: expected entropy after one reading (uniform prior, whole domain)")
    ax.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    fig.savefig(OUT / "fig5_expected_entropy.png", dpi=120)
    plt.close(fig)

    belief = uie.Belief(num_classes=K)
    v_before = belief.information_value(precise)
    gained = belief.update(15, wide)
    v_after = belief.information_value(precise)
    print(
        f"after a wide reading of 15 (truth 19): H = {belief.entropy():.3f} bits "
        f"({gained:.3f} removed), MAP class {belief.map_class()}, "
        f"precise V {v_before:.4f} -> {v_after:.4f} bits"
    )
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.bar(classes, belief.probabilities, width=1.0)
    ax.axvline(19, color="k", ls="--", lw=1, label="true class 19")
    ax.axvspan(5, 25, color="tab:orange", alpha=0.15, label="precise sensor range [5, 25]")
    ax.set(xlabel="class x", ylabel="p(x | z = 15)", xlim=(1, 60))
    ax.set_title("Fig. 6: belief after one wide reading")
    ax.legend()
    fig.tight_layout()
    fig.savefig(OUT / "fig6_belief_after_reading.png", dpi=120)
    plt.close(fig)
    print(f"wrote {OUT / 'fig5_expected_entropy.png'} and {OUT / 'fig6_belief_after_reading.png'}")


if __name__ == "__main__":
    main()
