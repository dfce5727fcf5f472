"""The 3-D view (`stplace view`, docs/view.md) in a real browser: headless Chromium with
WebGL through SwiftShader.

1. The page loads without a script error and its summary counts the meshes, cones and
   steps the problem has.
2. At chosen steps each head's state on the page is the one `timeline` gives at that step
   (its _sky, _sun, _earth, _moon, _structure and _stars columns, in the view's order of
   causes: the structure first, then too few stars, one cause alone, several).
3. A screenshot is not blank, and with everything but the mesh hidden (?only=mesh) the mesh
   covers part of the picture.
4. The file stays small: a day at 10 s under 5 MB.

usage: view_check.py STPLACE CHROMIUM PROBLEMS_DIR WORK_DIR
"""
import csv
import html
import io
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report_screenshot import Verdicts, decode_png  # noqa: E402

FLAGS = ["--headless", "--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--hide-scrollbars", "--virtual-time-budget=4000"]


def chromium(chrome, work, *args):
    profile = os.path.join(work, "chromium-view-profile")
    return subprocess.run([chrome, *FLAGS, "--user-data-dir=" + profile, *args], check=True,
                          capture_output=True, timeout=120, text=True).stdout


def summary(chrome, work, page, query):
    dom = chromium(chrome, work, "--window-size=1300,800", "--dump-dom",
                   "file://" + os.path.abspath(page) + query)
    found = re.search(r'<pre id="summary">(.*?)</pre>', dom, re.S)
    return json.loads(html.unescape(found.group(1))) if found and found.group(1) else None


def expected_state(row, head):
    """The view's state from a timeline row (docs/view.md: the causes' order)."""
    if row[head + "_sky"] == "1":
        return "sky"
    if row.get(head + "_structure") == "1":
        return "structure"
    causes = [c for c in ("sun", "earth", "moon") if row.get(head + "_" + c) == "1"]
    poor = head + "_stars" in row and int(row[head + "_stars"]) < int(row["_min_stars_" + head])
    if poor and not causes:
        return "stars"
    if len(causes) == 1 and not poor:
        return causes[0]
    if not causes and not poor:
        return "no measurement"
    return "several"


def ink_share(png, background=(0x10, 0x13, 0x1a), right=940):
    width, height, rows, channels = decode_png(png)
    ink = total = 0
    for y in range(0, height, 4):
        line = rows[y]
        for x in range(0, min(width, right), 4):
            r, g, b = line[x * channels], line[x * channels + 1], line[x * channels + 2]
            ink += abs(r - background[0]) + abs(g - background[1]) + abs(b - background[2]) > 30
            total += 1
    return ink / total


def main():
    binary, chrome, problems, work = sys.argv[1:5]
    os.makedirs(work, exist_ok=True)
    verdict = Verdicts()

    cases = [("smallsat_structure", ["--set", "trackers.0.az_deg=-150", "--set", "trackers.0.el_deg=40"]),
             ("pushbroom_786_wing", []), ("narrow_field_stars", [])]
    for name, extra in cases:
        problem = os.path.join(problems, name + ".json")
        page = os.path.join(work, name + ".view.html")
        subprocess.run([binary, "view", problem, "--out", page, *extra], check=True)
        doc = json.load(open(problem))
        table = subprocess.run([binary, "timeline", problem, "--set", "simulation.replications=1", *extra],
                               check=True, capture_output=True, text=True).stdout
        rows = list(csv.DictReader(io.StringIO(table)))
        heads = [t.get("name", "ST%d" % (i + 1)) for i, t in enumerate(doc["trackers"])]
        for i, t in enumerate(doc["trackers"]):
            for r in rows:
                r["_min_stars_" + heads[i]] = str(t.get("min_stars", 0))
        first = summary(chrome, work, page, "")
        ok = first is not None and not first.get("errors") and first["cones"] == len(heads)
        verdict(ok, f"{name}: loads without a script error, one cone a head ({first})"[:200])
        if not ok:
            continue
        meshes = (1 if name != "pushbroom_786_wing" else 2)
        verdict(first["meshes"] == meshes, f"{name}: {first['meshes']} meshes drawn, {meshes} expected")
        steps = first["steps"]
        chosen = [0, steps // 3, steps // 2 + 7, steps - 1]
        got = summary(chrome, work, page, f"?step={chosen[1]}&check=" + ",".join(map(str, chosen)))
        verdict(got is not None and got["step"] == chosen[1], f"{name}: ?step= sets the step")
        for check in (got or {}).get("checks", []):
            k = check["step"]
            want = [expected_state(rows[k], h) for h in heads]
            have = [s["state"] for s in check["states"]]
            verdict(have == want and check["mode"] == rows[k]["mode"],
                    f"{name}: step {k}: the page's mode {check['mode']} and states {have} are the "
                    f"timeline's {rows[k]['mode']} and {want}")
        png = os.path.join(work, name + ".view.png")
        chromium(chrome, work, "--window-size=1300,800", "--screenshot=" + png,
                 "file://" + os.path.abspath(page) + f"?step={steps // 3}")
        share = ink_share(png)
        verdict(share > 0.1, f"{name}: the screenshot is not blank ({100 * share:.0f} % drawn)")
        chromium(chrome, work, "--window-size=1300,800", "--screenshot=" + png,
                 "file://" + os.path.abspath(page) + "?only=mesh")
        share = ink_share(png)
        verdict(0.003 < share < 0.9, f"{name}: the mesh alone covers {100 * share:.1f} % of the view")
    day = os.path.join(work, "day.view.html")
    subprocess.run([binary, "view", os.path.join(problems, "pushbroom_786_wing.json"), "--orbits",
                    "14.3", "--out", day], check=True)
    size = os.path.getsize(day) / 1e6
    verdict(size < 5, f"a day at 10 s is {size:.2f} MB (under 5)")
    return verdict.exit_status()


if __name__ == "__main__":
    sys.exit(main())
