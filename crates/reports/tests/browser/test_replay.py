"""The replay page in a real browser (headless Chromium, driven by Playwright): it loads from
disk with no console error, its own controls seek, step, play and pause, the robots are drawn
where the trace says, the drawn pixels are the objects', and a scenario's strings cannot
inject anything. Run by `cargo xtask browser`."""

import io
import json
import math
import os
import subprocess
from pathlib import Path

import pytest
from PIL import Image
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[4]
COMPARE = ROOT / "target/release/compare"
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
COLOURS = [(0x1F, 0x77, 0xB4), (0xD6, 0x27, 0x28), (0x2C, 0xA0, 0x2C)]
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]


def compare(*args):
    subprocess.run([str(COMPARE), *map(str, args)], check=True, capture_output=True, cwd=ROOT)


def trace(scenario, planner, tmp):
    out = tmp / f"{planner.replace('/', '_')}.csv"
    compare("run", scenario, "--planner", planner, "--trace", out)
    rows = [line.split(",") for line in out.read_text().splitlines()[1:]]
    return [(float(r[2]), float(r[3])) for r in rows]


@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


def open_page(browser, path):
    page = browser.new_page(viewport={"width": 1240, "height": 1000})
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("request", lambda r: errors.append(f"requested {r.url}") if not r.url.startswith("file:") else None)
    page.goto(path.as_uri())
    page.wait_for_selector("body[data-ready=true]")
    return page, errors


def frame_of(page):
    return int(page.locator("#frame").input_value())


def drawn(page, run):
    c = page.locator(f'circle.robot[data-run="{run}"]')
    return float(c.get_attribute("cx")), float(c.get_attribute("cy"))


PLANNERS = ["mouton", "wilschut/corrected", "dwa+safe"]


def test_the_controls_seek_and_the_robots_are_where_the_trace_says(browser, tmp_path):
    scenario = ROOT / "bench-scenarios/mfile_move1_diag_headon.json"
    page_file = tmp_path / "three.html"
    compare("replay", scenario, *sum((["--planner", p] for p in PLANNERS), []), "--out", page_file)
    traces = [trace(scenario, p, tmp_path) for p in PLANNERS]
    page, errors = open_page(browser, page_file)
    frames = int(page.locator("#frame").get_attribute("max")) + 1
    assert frames == max(len(t) for t in traces)

    def check(k):
        for run, t in enumerate(traces):
            x, y = drawn(page, run)
            ex, ey = t[min(k, len(t) - 1)]
            assert abs(x - ex) <= 0.0005 and abs(y - ey) <= 0.0005, (run, k, (x, y), (ex, ey))

    k = frames // 3
    page.locator("#frame").fill(str(k))          # the slider
    assert frame_of(page) == k
    check(k)
    # The README's picture (docs/replay.png is a copy of it).
    page.locator("#show-influence").check()
    page.locator("#frame").fill("48")            # the obstacle about to pass the robots
    page.screenshot(path=str(ROOT / "target/replay-screenshot.png"), full_page=True)
    page.locator("#show-influence").uncheck()
    page.locator("#frame").fill(str(k))
    check(k)
    page.locator("#next").click()                # one step on
    check(k + 1)
    page.locator("#prev").click()
    page.locator("#prev").click()
    check(k - 1)
    page.locator("h1").click()                   # the keyboard, from the page
    page.keyboard.press("ArrowRight")
    check(k)
    page.keyboard.press("Shift+ArrowRight")
    check(k + 10)
    page.keyboard.press("End")
    check(frames - 1)
    assert page.locator('circle.robot[data-ended="true"]').count() == 3
    page.keyboard.press("Home")
    check(0)
    # The status and the charts' cursors follow the frame.
    page.locator("#frame").fill(str(k))
    assert f"step {k} of {frames - 1}" in page.locator("#status").text_content()
    cursors = page.locator("line.cursor")
    assert cursors.count() == 4
    x_mid = float(cursors.nth(0).get_attribute("x1"))
    page.locator("#frame").fill("0")
    assert float(cursors.nth(0).get_attribute("x1")) < x_mid
    assert errors == []


def test_play_pause_speed_and_toggles(browser, tmp_path):
    page_file = tmp_path / "one.html"
    compare("replay", ROOT / "bench-scenarios/mfile_move4_bottom_to_top.json", "--planner", "mouton", "--out", page_file)
    page, errors = open_page(browser, page_file)
    speeds = page.locator("#speed option").evaluate_all("os => os.map(o => Number(o.value))")
    assert min(speeds) == 0.1 and max(speeds) == 10 and 1 in speeds
    # At 1x the episode lasts seconds, so the pause lands while it plays: at 10x it could end
    # first, and the click would then start it again from the beginning (CI saw that race).
    page.locator("#speed").select_option("1")
    page.locator("#play").click()
    page.wait_for_function("Number(document.getElementById('frame').value) > 5")
    page.locator("#play").click()                # pause
    page.wait_for_function("document.getElementById('play').textContent === '\u25b6'")
    paused = frame_of(page)
    last = int(page.locator("#frame").get_attribute("max"))
    assert 5 < paused < last
    page.wait_for_timeout(300)
    assert frame_of(page) == paused
    page.locator("#speed").select_option("10")
    page.locator("h1").click()
    page.keyboard.press(" ")                     # space plays again
    page.wait_for_function(f"Number(document.getElementById('frame').value) > {paused}")
    page.keyboard.press(" ")
    # Rings on demand; ghosts and virtual obstacles appear over their spans.
    assert page.locator("#layer-influence").evaluate("e => getComputedStyle(e).display") == "none"
    page.locator("#show-influence").check()
    assert page.locator("#layer-influence").evaluate("e => getComputedStyle(e).display") != "none"
    page.locator("#show-braking").check()
    assert page.locator("circle.braking").count() == 1
    markers = page.locator("circle.marker")
    assert markers.count() > 0
    page.locator("#frame").fill("0")
    shown_at_start = markers.evaluate_all("ms => ms.filter(m => m.style.display !== 'none').length")
    page.keyboard.press("End")
    shown_at_end = markers.evaluate_all("ms => ms.filter(m => m.style.display !== 'none').length")
    assert shown_at_start == 0 and shown_at_end >= 0
    ever = markers.evaluate_all("ms => ms.map(m => m.getAttribute('class'))")
    assert any("virtual" in c for c in ever)
    assert errors == []


def test_the_drawn_pixels_are_the_objects(browser, tmp_path):
    scenario = ROOT / "bench-scenarios/ch8_2_2_three_obstacles.json"
    page_file = tmp_path / "pixels.html"
    compare("replay", scenario, "--planner", "wilschut/corrected", "--planner", "dwa", "--out", page_file)
    page, errors = open_page(browser, page_file)
    frames = int(page.locator("#frame").get_attribute("max")) + 1
    page.locator("#frame").fill(str(frames // 2))
    page.locator("#show-arrows").uncheck()
    field = page.locator("#field")
    box = field.bounding_box()
    shot = Image.open(io.BytesIO(field.screenshot())).convert("RGB")
    scale = shot.width / box["width"]

    def pixel(locator):
        b = locator.bounding_box()  # of the screenshot taken last
        return shot.getpixel((int((b["x"] - box["x"] + b["width"] / 2) * scale),
                              int((b["y"] - box["y"] + b["height"] / 2) * scale)))

    for run in range(2):
        got = pixel(page.locator(f'circle.robot[data-run="{run}"]'))
        assert all(abs(a - b) <= 24 for a, b in zip(got, COLOURS[run])), (run, got)
    for i in range(page.locator("circle.obstacle").count()):
        r, g, b = pixel(page.locator(f'circle.obstacle[data-index="{i}"]'))
        assert abs(r - g) <= 12 and abs(g - b) <= 12 and 120 <= r <= 200, (i, (r, g, b))
    # The target, at the start, before a robot stands on it.
    page.locator("#frame").fill("0")
    shot = Image.open(io.BytesIO(field.screenshot())).convert("RGB")
    r, g, b = pixel(page.locator("#target"))
    assert r > 200 and g > 170 and b < 90, (r, g, b)
    assert errors == []


def test_a_scenarios_strings_cannot_inject_anything(browser, tmp_path):
    v = json.loads((ROOT / "bench-scenarios/ch8_1_one_obstacle.json").read_text())
    v["name"] = "</script><script>window.pwned=1</script><!--"
    v["description"] = '<img src=x onerror="window.pwned=2"> & </title><b>bold</b>'
    evil = tmp_path / "evil.json"
    evil.write_text(json.dumps(v))
    page_file = tmp_path / "evil.html"
    compare("replay", evil, "--planner", "wilschut", "--out", page_file)
    page, errors = open_page(browser, page_file)
    assert page.evaluate("window.pwned") is None
    assert page.locator("img").count() == 0 and page.locator("b").count() == 0
    assert page.locator("#title").text_content().startswith(v["name"])
    assert page.locator("#description").text_content() == v["description"]
    assert page.title().startswith(v["name"])
    assert errors == []


def test_a_barn_replay_plays(browser, tmp_path):
    page_file = tmp_path / "barn.html"
    compare("barn", "--world", "17", "--planner", "dwa+guided", "--planner", "wilschut/corrected+guided+tuned",
            "--condition", "ideal", "--replay", page_file)
    page, errors = open_page(browser, page_file)
    assert page.locator("circle.obstacle").count() > 100
    page.keyboard.press("End")
    assert page.locator("circle.robot").count() >= 2
    assert errors == []


def embedded(path):
    html = path.read_text()
    start = html.index('<script id="replay-data" type="application/json">')
    body = html[html.index(">", start) + 1:html.index("</script>", start)]
    return json.loads(body)


def test_a_challenge_replay_shows_the_heading_and_what_the_planner_perceived(browser, tmp_path):
    page_file = tmp_path / "challenge.html"
    compare("barn", "--world", "17", "--planner", "dwa", "--condition", "challenge", "--replay", page_file)
    run = embedded(page_file)["runs"][0]
    seen, every = run["seen"]["steps"], run["seen"]["every"]
    page, errors = open_page(browser, page_file)
    for k in [0, 301, len(run["x"]) // 2, len(run["x"]) - 1]:
        page.locator("#frame").fill(str(k))
        # The heading: a line from the robot's centre, along the recorded heading.
        line = page.locator('line.heading[data-run="0"]')
        x1, y1, x2, y2 = (float(line.get_attribute(a)) for a in ("x1", "y1", "x2", "y2"))
        assert abs(x1 - run["x"][k] / 1000) <= 0.0005 and abs(y1 - run["y"][k] / 1000) <= 0.0005
        h = run["h"][k] / 1000
        assert abs(math.atan2(y2 - y1, x2 - x1) - math.atan2(math.sin(h), math.cos(h))) < 1e-3, (k, h)
        # The circles the planner was given at the last recorded step, and no more.
        flat = seen[k // every]
        group = page.locator('g.perceived[data-run="0"]')
        assert int(group.get_attribute("data-step")) == (k // every) * every
        shown = group.locator("circle.seen:visible")
        assert shown.count() == len(flat) // 3 > 0, k
        first = shown.nth(0)
        assert abs(float(first.get_attribute("cx")) - flat[0] / 1000) <= 0.0005
        assert abs(float(first.get_attribute("cy")) - flat[1] / 1000) <= 0.0005
    page.locator("#show-perceived").uncheck()
    assert page.locator("#layer-perceived").is_hidden()
    assert errors == []
