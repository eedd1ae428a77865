"""Bad input from Python: every case of the `compare` binary's bad-input catalogue
(`docs/errors.json`, written by `crates/compare/tests/bad_input.rs`) that has a Python form is
replayed through the package, and must raise a `ValueError` (`InputError`) with the binary's
message, the flags named as keywords, and leave no output behind."""

import json
import os

import pytest

import potential_fields as pf
from conftest import ROOT

CATALOGUE = json.loads((ROOT / "docs/errors.json").read_text())

# Cases with no Python form: the package has no trace file, no merge, no reproduce, and no
# replay or MCAP file of a benchmark world (an episode's are `Episode.replay` and `to_mcap`).
NO_PYTHON_FORM = {
    "unwritable trace file",
    "merge of an unfinished shard",
    "merge of the same shard twice",
    "merge with a shard missing",
    "a study's negative settling window",
    "a reading whose first value is not the default",
    "replay with no planner",
    "replay of a cell beyond the sweep",
    "a benchmark world without a replay",
    "a benchmark world that does not exist",
    "a trial without a replay",
    "an MCAP file of a benchmark without a world",
}

# How the binary's flags read in Python's messages.
KEYWORDS = [
    ("--set:", "settings:"),
    ("--settle:", "settle:"),
    ('--shard "', 'shard "'),
    ("--robot:", "robot:"),
    ("--sensing:", "sensing:"),
    ("--v-max:", "v_max:"),
    ("--control-period:", "control_period:"),
    ("--trials:", "trials:"),
    ("--clock:", "clock:"),
    ("--body:", "body:"),
    ("--condition:", "conditions:"),
    ("--planner:", "planners:"),
    ("--robot, --sensing, --v-max and --control-period", "robot, sensing, v_max and control_period"),
    ("--robot, --sensing, --v-max or --control-period", "robot, sensing, v_max or control_period"),
    ("--max-obstacles)", "max_obstacles=)"),
    ("--max-steps-limit)", "max_steps_limit=)"),
    ("--max-cells)", "max_cells=)"),
]


def python_message(message: str, folder) -> str:
    for flag, keyword in KEYWORDS:
        message = message.replace(flag, keyword)
    return message.replace("<dir>", str(folder)).replace("<repo>", str(ROOT))


def value(text: str):
    try:
        return json.loads(text)
    except ValueError:
        return text


def options(args):
    """The flags of a command line: `{flag: [values]}`, and its positional arguments."""
    flags, positional, i = {}, [], 0
    while i < len(args):
        a = args[i]
        if a.startswith("--"):
            if "=" in a:
                name, v = a[2:].split("=", 1)
            elif a in ("--guided", "--quiet") or i + 1 == len(args):
                name, v = a[2:], True
            else:
                name, v = a[2:], args[i + 1]
                i += 1
            flags.setdefault(name, []).append(v)
        else:
            positional.append(a)
        i += 1
    return flags, positional


def one(flags, name, convert=lambda v: v):
    return convert(flags[name][-1]) if name in flags else None


def replay(command, flags, positional, folder):
    if command == "run":
        sc = pf.Scenario.load(positional[0])
        sets = dict(s.split("=", 1) for s in flags.get("set", []))
        pf.run(
            sc,
            one(flags, "planner"),
            guided=bool(one(flags, "guided")),
            settings={k: value(v) for k, v in sets.items()},
            settle=one(flags, "settle", float),
        )
    elif command == "sweep":
        pf.sweep(positional[0], out=one(flags, "out"), shard=one(flags, "shard"), progress=False)
    elif command in ("barn", "dynabarn"):
        run = pf.barn if command == "barn" else pf.dynabarn
        files = ({"worlds": one(flags, "worlds"), "paths": one(flags, "paths")} if command == "barn"
                 else {"keyframes": one(flags, "keyframes")})
        run(
            root=ROOT,
            **files,
            entrants=one(flags, "entrants"),
            planners=flags.get("planner", []),
            robot=one(flags, "robot"),
            sensing=one(flags, "sensing"),
            v_max=one(flags, "v-max", float),
            control_period=one(flags, "control-period", float),
            trials=one(flags, "trials", int),
            clock=one(flags, "clock"),
            body=one(flags, "body"),
            conditions=flags.get("condition", []),
            out=one(flags, "out"),
            progress=False,
        )
    else:
        raise AssertionError(f"no Python form for {command}")


def case_ids():
    return [c["title"] for c in CATALOGUE]


def test_the_catalogue_is_the_binarys():
    assert len(CATALOGUE) >= 60
    titles = set(case_ids())
    assert NO_PYTHON_FORM <= titles, NO_PYTHON_FORM - titles


@pytest.mark.parametrize("case", CATALOGUE, ids=case_ids())
def test_bad_input_raises_the_binarys_message(case, tmp_path):
    if case["title"] in NO_PYTHON_FORM:
        pytest.skip("no Python form")
    if case["file"] and case["body"] is None:
        pytest.skip("the case's file is too large to keep in the catalogue")
    if case["file"]:
        (tmp_path / case["file"]).write_text(case["body"].replace("<repo>", str(ROOT)))
    fill = lambda a: (a.replace("{file}", str(tmp_path / (case["file"] or "none")))
                      .replace("{dir}", str(tmp_path)).replace("<repo>", str(ROOT)))
    args = [fill(a) for a in case["args"]]
    flags, positional = options(args[1:])
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        with pytest.raises(pf.InputError) as raised:
            replay(args[0], flags, positional, tmp_path)
    finally:
        os.chdir(cwd)
    assert isinstance(raised.value, ValueError)
    assert str(raised.value) == python_message(case["message"], tmp_path)
    if "set" in flags and str(raised.value).startswith("settings:"):
        assert isinstance(raised.value, pf.SettingsError)
    if args[0] == "run" and str(raised.value).startswith(str(tmp_path / "scenario.json")):
        # The file's own planner settings are settings; everything else in it is the scenario.
        kind = pf.SettingsError if "field `settings." in str(raised.value) else pf.ScenarioError
        assert isinstance(raised.value, kind)
    assert not (tmp_path / "out").exists(), "left an output behind"


def test_a_large_scenario_over_the_limit_names_the_keyword(tmp_path):
    body = {"name": "many", "field": {"left": 0, "bottom": 0, "right": 5, "top": 5}, "dt": 0.03125,
            "max_steps": 100, "robot": {"position": [0, 0], "radius": 0, "mass": 1, "v_max": 4, "a_max": 5, "tau0": 5},
            "target": {"position": [4, 4]}, "obstacles": [{"centre": [2.5, 0.5], "radius": 0.01}] * 11}
    path = tmp_path / "many.json"
    path.write_text(json.dumps(body))
    with pytest.raises(pf.ScenarioError, match=r"11 obstacles exceed the limit of 10 \(raise it with max_obstacles=\)"):
        pf.Scenario.load(path, max_obstacles=10)
    assert pf.Scenario.load(path).obstacle_count == 11


def test_unknown_planners_and_settings_name_themselves(in_root):
    sc = pf.Scenario.load("bench-scenarios/ch8_1_one_obstacle.json")
    with pytest.raises(pf.SettingsError, match=r'planner: unknown planner "rrt" \(known: mouton, wilschut/corrected'):
        pf.run(sc, "rrt")
    with pytest.raises(pf.SettingsError, match="profile: unknown planner"):
        pf.Planner("wilschut", profile="sloppy")
    with pytest.raises(pf.SettingsError, match=r"settings: unknown setting `escape.gian` \(known: "):
        pf.run(sc, "wilschut", escape={"gian": 1})
    with pytest.raises(pf.SettingsError, match=r"settings: unknown setting `speed`"):
        pf.Planner("dwa", speed=3)
    with pytest.raises(pf.SettingsError, match=r"setting `alpha_v`: must be zero or positive, got -1"):
        pf.planner_config("wilschut", alpha_v=-1)
    with pytest.raises(pf.SettingsError, match=r"`escape.gain`: cannot be a setting"):
        pf.run(sc, "wilschut", escape={"gain": object()})
    with pytest.raises(pf.InputError, match="max_steps: must be at least 1"):
        pf.run(sc, "wilschut", max_steps=0)


def test_scenarios_from_text_and_dicts_name_the_field():
    with pytest.raises(pf.ScenarioError, match=r"^field `robot.v_max`: must be positive, got -4$"):
        pf.scenario(robot={"v_max": -4})
    with pytest.raises(pf.ScenarioError, match=r"^mine: the file is empty$"):
        pf.Scenario.from_json("  ", source="mine")
    with pytest.raises(pf.ScenarioError, match=r"obstacles: expected \(x, y, radius\)"):
        pf.scenario(obstacles=[(1, 2)])
