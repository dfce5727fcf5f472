"""The Python module against the command line: the same documents, bit for bit, and the
module's own behaviour (overrides, errors, warnings, threads, progress, Ctrl-C)."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import warnings

import numpy as np
import pytest

import stplace

PROBLEMS = ["problems/sso500_imager.json", "problems/sso500_datasheet.json",
            "problems/smallsat_structure.json", "problems/agile_imager_slews.json",
            "problems/sso500_knowledge.json"]


def without(d, *keys):
    return {k: v for k, v in d.items() if k not in keys}


@pytest.mark.parametrize("path", PROBLEMS)
def test_evaluate_is_the_command_lines_json(cli, path):
    assert stplace.load(path).evaluate(threads=2) == cli.json("evaluate", path)


def test_reference_path_and_threads(cli):
    path = "problems/sso500_datasheet.json"
    p = stplace.load(path)
    assert p.evaluate(reference=True, threads=1) == cli.json("evaluate", path, "--reference")
    # Same result on any number of threads.
    assert p.evaluate(threads=1) == p.evaluate(threads=2)


def test_overrides_as_dict_list_and_with_set(cli):
    path = "problems/sso500_imager.json"
    want = cli.json("evaluate", path, "--set", "orbit.ltan_h=6", "--set", "trackers.0.az_deg=30")
    as_list = stplace.load(path, set=["orbit.ltan_h=6", "trackers.0.az_deg=30"]).evaluate()
    assert as_list == want
    # A dict writes its values as JSON: the recorded overrides differ only in spelling.
    as_dict = stplace.load(path, set={"orbit.ltan_h": 6, "trackers.0.az_deg": 30}).evaluate()
    assert as_dict == want
    chained = stplace.load(path).with_set({"orbit.ltan_h": 6}).with_set(["trackers.0.az_deg=30"])
    assert chained.evaluate() == want
    assert chained.overrides == ["orbit.ltan_h=6", "trackers.0.az_deg=30"]


def test_dict_and_text_sources_give_the_files_numbers():
    path = "problems/sso500_imager.json"
    with open(path) as f:
        text = f.read()
    from_file = without(stplace.load(path).evaluate(), "provenance")
    from_text = stplace.load(text).evaluate()
    from_dict = stplace.load(json.loads(text)).evaluate()
    assert without(from_text, "provenance") == from_file
    assert without(from_dict, "provenance") == from_file
    assert from_text["provenance"]["input"] == "<text>"
    assert from_dict["provenance"]["input"] == "<dict>"


def test_check_and_resolved(cli):
    path = "problems/smallsat_structure.json"
    p = stplace.load(path)
    assert p.check() == cli.json("check", path)
    assert p.check(resolved=True)["resolved"] == p.resolved()
    assert p.tracker_names == ["ST1", "ST2", "ST3"]
    assert p.draw().startswith("<svg") or p.draw().startswith("<?xml")


def test_map_is_the_command_lines_json_as_arrays(cli, tmp_path):
    path = "problems/sso500_datasheet.json"
    want = cli.json("map", path, "--tracker", "ST2", "--grid-deg", "10", "--az", "-90,90")
    m = stplace.load(path).map("ST2", grid_deg=10, az_deg=(-90, 90), svg=tmp_path / "m.svg")
    assert np.array_equal(m["az_deg"], want["az_deg"])
    assert np.array_equal(m["el_deg"], want["el_deg"])
    n_az, n_el = len(want["az_deg"]), len(want["el_deg"])
    for layer in ("t_rel", "sun_blinded", "earth_blocked", "moon_blinded"):
        assert m[layer].shape == (n_el, n_az)
        # [i_el, i_az] here; the JSON's flat index is i_az * n_el + i_el.
        assert np.array_equal(m[layer], np.array(want[layer]).reshape(n_az, n_el).T), layer
    assert m["tracker"] == "ST2" and m["steps"] == want["steps"]
    assert (tmp_path / "m.svg").read_text().lstrip().startswith(("<svg", "<?xml"))


def test_map_with_structure_and_gain(cli):
    path = "problems/smallsat_structure.json"
    want = cli.json("map", path, "--what", "gain", "--grid-deg", "15")
    m = stplace.load(path).map(what="gain", grid_deg=15)
    n_az, n_el = len(want["az_deg"]), len(want["el_deg"])
    assert m["obstructed"].dtype == bool and m["obstructed"].any()
    assert np.array_equal(m["obstructed"], np.array(want["obstructed"], bool).reshape(n_az, n_el).T)
    assert np.array_equal(m["gain"], np.array(want["gain"]).reshape(n_az, n_el).T)
    assert (m["gain"][m["obstructed"]] == 0).all()


def test_devices_evaluate_and_map_are_the_command_lines(cli, tmp_path):
    path = "problems/sso500_devices.json"
    sets = ["simulation.replications=2", "simulation.duration_s=21600"]
    args = [a for s in sets for a in ("--set", s)]
    p = stplace.load(path, set=sets)
    assert p.evaluate() == cli.json("evaluate", path, *args)
    want = cli.json("map", path, "--device", "ANT1", "--grid-deg", "15", *args)
    m = p.map(device="ANT1", grid_deg=15, svg=tmp_path / "ant.svg")
    n_az, n_el = len(want["az_deg"]), len(want["el_deg"])
    for layer in ("linked", "contacts_per_orbit", "longest_gap_s"):
        assert np.array_equal(m[layer], np.array(want[layer]).reshape(n_az, n_el).T), layer
    assert m["device"] == "ANT1" and m["type"] == "relay_antenna"
    assert "Fraction of time linked" in (tmp_path / "ant.svg").read_text()
    with pytest.raises(stplace.InputError) as e:
        p.map(device="ANT1", what="sun_free")
    assert e.value.key_path == "what="  # the argument, not the CLI flag


def test_timeline_columns_are_the_command_lines(cli):
    path = "problems/sso500_datasheet.json"
    want = cli.json("timeline", path)
    t = stplace.load(path).timeline()
    assert list(t) == want["columns"]
    rows = want["rows"]
    for c, name in enumerate(want["columns"]):
        column = [row[c] for row in rows]
        if isinstance(column[0], str):
            assert list(t[name]) == column, name
        else:
            expected = np.array([np.nan if v is None else v for v in column], float)
            assert np.array_equal(t[name], expected, equal_nan=True), name
    assert len(t["t_s"]) == 8640 and set(t["mode"]) <= {"imaging", "sun_pointing", "eclipse"}


def test_optimize_is_the_command_lines_json(cli, tmp_path):
    path = "problems/sso500_imager.json"
    want = cli.json("optimize", path, "--max-evals", "40", "--seed", "3",
                    "--save-problem", tmp_path / "cli.json")
    calls = []
    got = stplace.load(path).optimize(max_evals=40, seed=3, threads=2,
                                      progress=lambda *a: calls.append(a),
                                      progress_interval_s=0, save_problem=tmp_path / "py.json")
    assert without(got, "wall_s") == without(want, "wall_s")
    assert got["provenance"]["overrides"] == ["optimizer.max_evals=40", "optimizer.seed=3"]
    assert [c[0] for c in calls] == list(range(1, 41)) and all(c[1] == 40 for c in calls)
    assert calls[-1][2] == pytest.approx(max(v for v in got["trace"] if v is not None))
    assert (tmp_path / "py.json").read_text() == (tmp_path / "cli.json").read_text()
    placed = stplace.load(tmp_path / "py.json").evaluate()
    assert placed["objective"] == got["objective"]


def test_requirement_bounds_and_costs_are_the_command_lines(cli):
    path = "problems/sso500_imager.json"
    asks = ["simulation.replications=2", "simulation.duration_s=21600",
            'constraints.min_at_least={"3": 0.999}', "constraints.min_t_rel=0.86"]
    args = [a for s in asks for a in ("--set", s)]
    want = cli.json("optimize", path, "--max-evals", "40", "--requirement-costs", *args)
    got = stplace.load(path, set=asks).optimize(max_evals=40, threads=2, requirement_costs=True)
    assert without(got, "wall_s") == without(want, "wall_s")
    assert [d["key"] for d in got["requirements_dropped"]] == ["constraints.min_at_least.3"]
    assert [c["key"] for c in got["requirement_costs"]] == ["constraints.min_t_rel"]
    with pytest.raises(TypeError, match="requirement_costs: expected True or False"):
        stplace.load(path).optimize(max_evals=5, requirement_costs="yes")


def test_progress_exception_stops_the_search_and_propagates():
    def progress(evaluations, max_evals, best):
        if evaluations == 5:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        stplace.load("problems/sso500_imager.json").optimize(max_evals=1000, progress=progress,
                                                             progress_interval_s=0)


def test_input_error_carries_the_key_path(cli):
    path = "problems/sso500_imager.json"
    with pytest.raises(stplace.InputError) as e:
        stplace.load(path, set={"trackers.1.fov_deg": 200})
    done = cli("evaluate", path, "--set", "trackers.1.fov_deg=200", check=False)
    assert done.returncode == 2
    assert done.stderr.strip() == f"stplace: error: {e.value}"
    assert e.value.key_path == "trackers.1.fov_deg"
    assert "200" in e.value.message and isinstance(e.value, ValueError)
    with pytest.raises(stplace.InputError) as e:
        stplace.load(path).map(what="cloud")
    assert e.value.key_path == "what="
    with pytest.raises(stplace.InputError):
        stplace.load("problems/no_such_file.json")
    with pytest.raises(stplace.InputError) as e:
        stplace.load('{"orbit": ')
    assert "line" in str(e.value)
    with pytest.raises(TypeError):
        stplace.load(42)


def test_warnings_and_strict():
    document = json.loads(open("problems/sso500_imager.json").read())
    document["simulation"]["duration_s"] = 3000  # shorter than one orbit: a warning
    with pytest.warns(stplace.ProblemWarning, match="simulation.duration_s"):
        stplace.load(document)
    with pytest.raises(stplace.InputError, match="refused by --strict"):
        stplace.load(document, strict=True)


def test_the_gil_is_released_while_it_computes():
    # Long enough (a few tenths of a second) that the counter must tick during it.
    p = stplace.load("problems/sso500_imager.json", set={"simulation.replications": 256})
    done = threading.Event()
    ticks = []

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.perf_counter()
    p.evaluate(threads=1)
    end = time.perf_counter()
    done.set()
    counter.join()
    during = [t for t in ticks if start < t < end]
    # With the GIL held, the counter would stand still for the whole evaluation.
    assert end - start > 0.05 and len(during) >= 5, (end - start, len(during))


def test_ctrl_c_stops_the_search_cleanly():
    # In a child interpreter: SIGINT arrives while the search runs with the GIL released.
    script = textwrap.dedent("""
        import os, signal, threading, time, stplace
        p = stplace.load("problems/sso500_imager.json", set={"simulation.replications": 32})
        threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        start = time.time()
        try:
            p.optimize(max_evals=100000, threads=1)
            print("not interrupted")
        except stplace.Interrupted as e:
            r = e.result
            print("interrupted", r["interrupted"], 0 < r["evaluations"] < 100000,
                  r["objective"] is not None, round(time.time() - start) < 30)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120, env=dict(os.environ))
    assert done.stdout.strip() == "interrupted True True True True", done.stdout + done.stderr


def test_version_matches_the_command_line(cli):
    assert cli("--version").stdout.strip() == f"stplace {stplace.__version__}"


def test_ccsds_files_from_both_front_ends_replay_the_flight(cli, tmp_path):
    path = "problems/sso500_imager.json"
    one = {"simulation.epoch_spread_days": 0, "simulation.replications": 1}
    p = stplace.load(path, set=one)
    p.timeline(oem=tmp_path / "py.oem", aem=tmp_path / "py.aem")
    cli("timeline", path, "--set", "simulation.epoch_spread_days=0", "--set",
        "simulation.replications=1", "--oem", tmp_path / "cli.oem", "--aem", tmp_path / "cli.aem",
        "--out", tmp_path / "t.csv")
    for kind in ("oem", "aem"):
        assert (tmp_path / f"py.{kind}").read_text() == (tmp_path / f"cli.{kind}").read_text()
    replay = p.with_set({"orbit": {"oem_file": str(tmp_path / "py.oem")},
                         "attitude.aem_file": str(tmp_path / "py.aem")})
    assert replay.check()["orbit_file"] == str(tmp_path / "py.oem")
    a, b = p.evaluate(), replay.evaluate()
    for x, y in zip(a["trackers"], b["trackers"]):
        assert abs(x["t_rel"] - y["t_rel"]) < 1e-3
    with pytest.raises(stplace.InputError) as e:
        p.with_set({"simulation.replications": 2, "simulation.epoch_spread_days": 30,
                    "orbit": {"oem_file": str(tmp_path / "py.oem")}})
    assert e.value.key_path == "orbit.oem_file" and "covers" in e.value.message


def test_sweep_is_the_command_lines(cli, tmp_path):
    sweep = "tests/data/sweeps/lhs_evaluate.json"
    cli("sweep", sweep, "--out", tmp_path / "cli", "--threads", "1")
    got = stplace.sweep(sweep, tmp_path / "py", threads=2)
    for f in ("cases.jsonl", "cases.csv", "summary.json"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    assert len(got["cases"]) == 7 and got["summary"]["complete"] is True
    assert [c["case"] for c in got["cases"]] == list(range(7))
    with pytest.raises(stplace.InputError) as e:
        stplace.sweep({"problem": "problems/sso500_imager.json", "axes": []}, tmp_path / "bad")
    assert e.value.key_path == "axes"


def test_a_problem_pickles_and_copies(tmp_path):
    """A Problem goes to a process pool: it pickles as its source and overrides, and is
    rebuilt from them; a deep copy is the same problem loaded again."""
    import copy
    import pickle
    p = stplace.load("problems/smallsat_structure.json",
                     set={"simulation.replications": 1, "simulation.duration_s": 6000})
    again = pickle.loads(pickle.dumps(p))
    assert again.overrides == p.overrides and again.source == p.source
    assert again.evaluate(threads=1) == p.evaluate(threads=1)
    deep = copy.deepcopy(p)
    assert deep is not p and deep.evaluate(threads=1) == p.evaluate(threads=1)
    assert copy.copy(p) is p  # immutable: a shallow copy is itself


@pytest.mark.parametrize("call, message", [
    (lambda p: p.optimize(cache_mib=-5), "cache_mib: must be in [0, 1e+07], got -5"),
    (lambda p: p.optimize(cache_mib=float("nan")), "cache_mib: must be in [0, 1e+07], got nan"),
    (lambda p: p.optimize(max_evals=-3), "max_evals: must be at least 1, got -3"),
    (lambda p: p.optimize(starts=2.5), "starts: expected a whole number, got 2.5"),
    (lambda p: p.optimize(seed=-7), "seed: must be in [0, 4.61169e+18], got -7"),
    (lambda p: p.optimize(progress_interval_s=-1), "progress_interval_s: must be at least 0"),
    (lambda p: p.evaluate(threads=-1), "threads: must be in [0, 1024] (0: every core), got -1"),
    (lambda p: p.evaluate(threads=5000), "threads: must be in [0, 1024]"),
    (lambda p: p.timeline(orbits=0), "orbits: must be in [0.01, 1000], got 0"),
    (lambda p: p.map(grid_deg=-2), "grid_deg: must be in [1e-09, 180], got -2"),
    (lambda p: stplace.load("problems/sso500_imager.json", max_steps=0.5),
     "max_steps: must be at least 1, got 0.5"),
    (lambda p: stplace._stplace.read_text_file("problems/sso500_imager.json", 0),
     "max_mib: must be in [0.001, 4096]"),
])
def test_numeric_arguments_are_checked_like_the_options(call, message):
    p = stplace.load("problems/sso500_imager.json", set={"simulation.replications": 1})
    with pytest.raises(ValueError) as e:
        call(p)
    assert message in str(e.value)


def test_deep_arguments_meet_the_json_depth_limit():
    """A 200-deep value given to load() or set= is refused by the nesting limit (64), named,
    before any recursion in the library (a --set value 60 000 deep overflowed the stack)."""
    deep = []
    for _ in range(200):
        deep = [deep]
    with pytest.raises(stplace.InputError) as e:
        stplace.load("problems/sso500_imager.json", set={"description": deep})
    assert "nested deeper than 64 levels" in e.value.message
    with pytest.raises(stplace.InputError) as e:
        stplace.load({"name": "x", "description": deep})
    assert "nested deeper than 64 levels" in e.value.message


def test_an_input_error_names_the_argument_not_the_flag():
    p = stplace.load("problems/sso500_imager.json", set={"simulation.replications": 1})
    with pytest.raises(stplace.InputError) as e:
        p.map("nope")
    assert e.value.key_path == "tracker=" and str(e.value).startswith("tracker=: no tracker named")
    with pytest.raises(stplace.InputError) as e:
        p.map(gain_term="zzz")
    assert e.value.key_path == "gain_term="


def test_intervals_are_the_command_lines(cli):
    path = "problems/sso500_imager.json"
    p = stplace.load(path, set={"simulation.replications": 1})
    assert p.intervals() == cli.json("intervals", path, "--set", "simulation.replications=1")
