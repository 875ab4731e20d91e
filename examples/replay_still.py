"""A still image of a 3-D replay, taken in headless Chromium (the docs' and README's picture):
opens the replay, moves to a step, and saves a screenshot.

Run: .venv/bin/python examples/replay_still.py out/paper_wall_replay.html docs/images/replay_still.png
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from PIL import Image

from uav_info_env.cli import HelpFormatter
from uav_info_env.render.headless_chromium import chromium, screenshot

GO_TO_STEP = """
const [step, done] = arguments;
const gd = document.querySelector('.plotly-graph-div');
const frames = gd._transitionData._frames;
const name = frames[Math.min(step < 0 ? frames.length + step : step, frames.length - 1)].name;
Plotly.animate(gd, [name], {mode: 'immediate', frame: {duration: 0, redraw: true}, transition: {duration: 0}})
  .then(() => done(name));
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("replay", type=Path, help="the replay (.html)")
    parser.add_argument("out", type=Path, help="the image to write (.png)")
    parser.add_argument("--step", type=int, default=-1, help="the step shown (negative: from the end)")
    parser.add_argument("--width", type=int, default=1100, help="window width, px")
    parser.add_argument("--height", type=int, default=700, help="window height, px")
    args = parser.parse_args()
    with chromium(args.width, args.height) as session:
        session.get(args.replay.resolve().as_uri())
        session.set_script_timeout(60)
        for _ in range(300):
            if session.execute_script(
                "return !!document.querySelector('.plotly-graph-div')?._transitionData?._frames?.length"
            ):
                break
            time.sleep(0.2)
        session.execute_async_script(GO_TO_STEP, args.step)
        time.sleep(1.0)  # let WebGL finish drawing
        image = screenshot(session)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image).save(args.out, optimize=True)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
