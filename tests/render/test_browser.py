"""The 3-D replay and the docs site in a real browser (headless Chromium): they render (the
screenshot is not blank), log no console error, and the replay has one frame per step; its
controls, clicked as a user clicks them, work: the slider moves the UAVs to the step under the
pointer, play runs the episode to its last step, the legend hides and shows traces. Without
Chromium these tests skip, and the session's summary (and `make test`'s last line) says so."""

from __future__ import annotations

import functools
import http.server
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
from browser import assert_not_blank, chromium, console_errors, screenshot

import uav_info_env as uie

pytest_plugins = ["pytester"]  # the skip-note test runs a pytest session of its own

ROOT = Path(__file__).resolve().parents[2]
STEPS = 15

FRAME_COUNT = """
const gd = document.querySelector('.plotly-graph-div');
return gd && gd._transitionData && gd._transitionData._frames ? gd._transitionData._frames.length : null;
"""
GO_TO_FRAME = """
const [name, done] = arguments;
const gd = document.querySelector('.plotly-graph-div');
Plotly.animate(gd, [name], {mode: 'immediate', frame: {duration: 0, redraw: true}, transition: {duration: 0}})
  .then(() => { const uavs = gd._fullData.find((t) => t.name === 'UAVs'); done([Array.from(uavs.x), Array.from(uavs.y)]); });
"""


UAV_XY = """
const gd = document.querySelector('.plotly-graph-div');
const uavs = gd._fullData.find((t) => t.name === 'UAVs');
return [Array.from(uavs.x), Array.from(uavs.y)];
"""
IDLE = """
const t = document.querySelector('.plotly-graph-div')._transitionData;
return !t._animationRaf && (!t._frameQueue || t._frameQueue.length === 0) && !t._frameWaitingCnt;
"""
REPLAY_STATE = """
const gd = document.querySelector('.plotly-graph-div');
const t = gd._transitionData, slider = document.querySelector('g.slider-group').__data__;
return {active: gd._fullLayout.sliders[0].active, dragging: slider._dragging, animating: !!t._animationRaf,
        queued: t._frameQueue ? t._frameQueue.length : null, frame: t._currentFrame ? t._currentFrame.name : null};
"""
SLIDER_DRAGGING = "return document.querySelector('g.slider-group').__data__._dragging"
SLIDER_ACTIVE = "return document.querySelector('.plotly-graph-div')._fullLayout.sliders[0].active"
VISIBLE = """
const gd = document.querySelector('.plotly-graph-div');
return gd.data.find((t) => t.name === arguments[0]).visible;
"""


def wait_for(session, script: str, timeout: float = 180.0):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(session, timeout, poll_frequency=0.2).until(lambda s: s.execute_script(script))


@pytest.mark.slow
def test_replay_renders_in_headless_chromium(tmp_path):
    env = uie.parallel_env("paper_wall", dynamics="kinematic")
    npz = uie.record_episode(env, uie.APFPolicy(env), tmp_path / "episode.npz", max_steps=STEPS, seed=2)
    recording = uie.load_recording(npz)
    html = uie.replay(npz)
    with chromium() as session:
        session.get(html.as_uri())
        assert wait_for(session, FRAME_COUNT) == STEPS + 1
        assert wait_for(session, "return document.querySelectorAll('.gl-container canvas').length")
        session.set_script_timeout(30)
        x, y = session.execute_async_script(GO_TO_FRAME, "10")
        np.testing.assert_allclose(x, recording.uav_positions[10, :, 0], atol=1e-3)
        np.testing.assert_allclose(y, recording.uav_positions[10, :, 1], atol=1e-3)
        image = screenshot(session)
        errors = console_errors(session)
    assert not errors, errors
    assert_not_blank(image)
    # The 3-D scene itself (the screen's middle, where the workspace is drawn) is not empty.
    h, w, _ = image.shape
    assert_not_blank(image[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4], min_colours=32)


def control(session, css: str, text: str):
    """The replay's control (a legend entry's toggle, a button) whose label is ``text``."""
    return session.execute_script(
        """const [css, text] = arguments;
        for (const item of document.querySelectorAll(css)) {
          if (item.textContent === text) return item;
        }
        return null;""", css, text,
    )  # fmt: skip


def legend_toggle(session, name: str):
    item = session.execute_script(
        """for (const entry of document.querySelectorAll('.legend .traces')) {
          if (entry.querySelector('.legendtext').textContent === arguments[0]) return entry.querySelector('.legendtoggle');
        }
        return null;""", name,
    )  # fmt: skip
    assert item is not None, f"no legend entry {name!r}"
    return item


def click(session, element, x_fraction: float = 0.5) -> None:
    """A real pointer click on ``element``, at ``x_fraction`` of its width: pressed, held for a
    tenth of a second as a hand does, released. (A press and release with nothing between them
    is, in about one try in four, not seen released by plotly's slider, which then stays in its
    dragging state and no longer follows the animation.)"""
    from selenium.webdriver.common.action_chains import ActionChains

    width = element.rect["width"]
    chain = ActionChains(session).move_to_element_with_offset(element, int((x_fraction - 0.5) * width), 0)
    chain.click_and_hold().pause(0.1).release().perform()


def click_slider(session, rail, x_fraction: float) -> None:
    """`click` on the slider's rail, then the slider let go. On a heavily loaded machine
    (load average above 20 on 2 cores) plotly's slider can still miss the release and stay in
    its dragging state; a user then clicks again, and so does this, at the same place."""
    from selenium.common.exceptions import TimeoutException

    for _ in range(3):
        click(session, rail, x_fraction)
        try:
            wait_until(session, lambda: not session.execute_script(SLIDER_DRAGGING), timeout=10)
            return
        except TimeoutException:
            continue
    wait_until(session, lambda: not session.execute_script(SLIDER_DRAGGING))


def play_to_the_end(session, play) -> None:
    """`click` on ▶ play, then the slider at the last step. A slider left in plotly's dragging
    state (a release it missed on a heavily loaded machine) holds the animation still; the
    release it missed is sent to the plot (where plotly listens for it), as the next mouse-up
    would, and play is clicked again, at most three times."""
    finished = lambda: session.execute_script(SLIDER_ACTIVE) == STEPS  # noqa: E731
    for _ in range(3):
        click(session, play)
        wait_until(session, lambda: finished() or session.execute_script(SLIDER_DRAGGING), timeout=180)
        if finished():
            return
        session.execute_script("document.querySelector('.plotly-graph-div').dispatchEvent(new MouseEvent('mouseup'))")
    wait_until(session, finished, timeout=180)


def wait_until(session, predicate, timeout: float = 60.0):
    """``predicate()`` once truthy; a timeout's message says where the replay stands then."""
    from selenium.common.exceptions import TimeoutException
    from selenium.webdriver.support.ui import WebDriverWait

    try:
        return WebDriverWait(session, timeout, poll_frequency=0.2).until(lambda _: predicate())
    except TimeoutException as timeout_error:
        state = session.execute_script(REPLAY_STATE) if session.execute_script(FRAME_COUNT) else None
        raise TimeoutException(f"after {timeout} s, replay state: {state}") from timeout_error


def uavs_at(session, positions: np.ndarray, step: int) -> None:
    """The drawn UAVs reach the recording's positions at ``step``, and the animation is over."""
    at = lambda: np.allclose(session.execute_script(UAV_XY), positions[step, :, :2].T, atol=1e-3)  # noqa: E731
    wait_until(session, at)
    wait_until(session, lambda: session.execute_script(IDLE))


@pytest.mark.slow
def test_replay_controls_work_when_clicked(tmp_path):
    env = uie.parallel_env("paper_wall", dynamics="kinematic")
    npz = uie.record_episode(env, uie.APFPolicy(env), tmp_path / "episode.npz", max_steps=STEPS, seed=2)
    positions = uie.load_recording(npz).uav_positions
    assert not np.allclose(positions[5, :, :2], positions[-1, :, :2], atol=1e-2)  # the UAVs move
    with chromium() as session:
        session.get(uie.replay(npz).as_uri())
        assert wait_for(session, FRAME_COUNT) == STEPS + 1
        wait_until(session, lambda: session.execute_script(IDLE))
        assert console_errors(session) == []

        # The slider: a click a third of the way along its rail goes to the step there.
        click_slider(session, wait_for(session, "return document.querySelector('.slider-rail-touch-rect')"), 1 / 3)
        step = wait_until(session, lambda: session.execute_script(SLIDER_ACTIVE) or None)
        assert abs(step - STEPS / 3) <= 1.5, step
        uavs_at(session, positions, step)
        assert console_errors(session) == []

        # Play: the episode runs on to its last step and the slider follows.
        play_to_the_end(session, control(session, ".updatemenu-button", "▶ play"))
        uavs_at(session, positions, STEPS)
        assert console_errors(session) == []

        # The legend: a click hides a shown trace and shows it again; a click shows one that
        # starts hidden (a UAV's whole path).
        visible = lambda name: session.execute_script(VISIBLE, name)  # noqa: E731
        assert visible("targets") in (True, None)
        click(session, legend_toggle(session, "targets"))
        wait_until(session, lambda: visible("targets") == "legendonly")
        click(session, legend_toggle(session, "targets"))
        wait_until(session, lambda: visible("targets") is True)
        assert visible("uav_0 whole path") == "legendonly"
        click(session, legend_toggle(session, "uav_0 whole path"))
        wait_until(session, lambda: visible("uav_0 whole path") is True)
        errors = console_errors(session)
    assert not errors, errors


@pytest.fixture(scope="module")
def docs_site(tmp_path_factory):
    """The docs site built (strict) in a scratch copy, its replay assets generated there."""
    work = tmp_path_factory.mktemp("docs")
    shutil.copytree(ROOT / "docs", work / "docs", ignore=shutil.ignore_patterns("generated"))
    shutil.copy(ROOT / "mkdocs.yml", work / "mkdocs.yml")
    (work / "uav_info_env").symlink_to(ROOT / "uav_info_env")
    (work / "results").symlink_to(ROOT / "results")  # the leaderboard's pages and the figures
    subprocess.run(
        [
            sys.executable,
            str(ROOT / "examples" / "record_videos.py"),
            "--out",
            str(work / "docs" / "generated"),
            "--steps",
            "20",
            "--quiet",
        ],
        check=True,
        timeout=300,
    )
    subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet", "-d", str(work / "site")],
        cwd=work,
        check=True,
        timeout=300,
    )

    class QuietHandler(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(QuietHandler, directory=str(work / "site"))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


@pytest.mark.slow
@pytest.mark.parametrize("page", ["", "visualisation/", "api/"])
def test_docs_pages_render_in_headless_chromium(docs_site, page):
    with chromium() as session:
        session.get(f"{docs_site}/{page}")
        wait_for(session, "return document.readyState === 'complete'")
        title = session.title
        if page == "visualisation/":
            # The embedded replay loaded inside its frame.
            session.switch_to.frame(session.find_element("css selector", "iframe"))
            assert wait_for(session, FRAME_COUNT) == 21
            session.switch_to.default_content()
        if page == "api/":
            assert session.find_elements("css selector", "[id='uav_info_env.envs.parallel.UavParallelEnv']")
        image = screenshot(session)
        errors = console_errors(session)
    assert "uav_info_env" in title
    assert not errors, errors
    assert_not_blank(image)


def test_skipped_browser_tests_leave_a_visible_line(pytester, monkeypatch) -> None:
    # A session where the browser tests skip for want of Chromium: the summary's last lines and
    # the note file (make test prints it last) say so, with the install command.
    pytester.makeconftest(
        (ROOT / "tests" / "conftest.py")
        .read_text()
        .replace("from fuzz_support import COUNTS, FAILURE_OUTCOMES", "COUNTS, FAILURE_OUTCOMES = {}, ()")
    )
    pytester.makepyfile(
        test_browser="import pytest\n\ndef test_replay():\n    pytest.skip('headless Chromium is not installed: apt-get install chromium chromium-driver')\n"
    )
    note = pytester.path / "note.txt"
    monkeypatch.setenv("UAV_INFO_ENV_BROWSER_NOTE", str(note))
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    result.assert_outcomes(skipped=1)
    line = "BROWSER TESTS SKIPPED (1): headless Chromium is not installed: apt-get install chromium chromium-driver; then run make test again"
    assert any(line in out for out in result.outlines)
    assert note.read_text() == line + "\n"
