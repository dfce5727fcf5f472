#!/usr/bin/env python3
"""Renders HTML study reports in headless Chromium and checks what a reader sees.

1. The default problem's report, as a screenshot: not blank (most of a report page is
   white, but its maps, tables and timeline must cover a real share of it with many
   colours).
2. Reports of several problems (the default; the Moon and lit/dark limb; the devices; the
   knowledge; yaw steering and a wing on a drive; a search that finds nothing feasible), each laid out by the browser at the
   default width with a checking script added to the page. It fails on: text cut by the
   edge of its figure (a clipped legend or title), a page that scrolls sideways, two
   ticks of one axis with the same label, two legend entries of one colour, and, where
   nothing is feasible, a convergence chart instead of the sentence saying so.

Standard library only (PNG decoded here).

Usage: report_screenshot.py STPLACE_BINARY CHROMIUM PROBLEMS_DIR WORKDIR
"""
import html
import os
import re
import struct
import subprocess
import sys
import zlib

WIDTH = 1100  # px: the window the reports are laid out in

# What the page must not show, found by the browser's own layout (getBoundingClientRect).
LAYOUT_CHECK = r"""
<script>
(function () {
  const problems = [];
  const pageWidth = document.documentElement.clientWidth;
  document.querySelectorAll('body > figure > svg, body > svg, figure > svg').forEach((svg, i) => {
    const s = svg.getBoundingClientRect();
    const name = `figure ${i + 1} (${(svg.querySelector('text') || {textContent: ''}).textContent.trim().slice(0, 50)})`;
    if (s.right > pageWidth + 1) problems.push(`${name}: wider than the page`);
    svg.querySelectorAll('text').forEach(t => {
      const label = t.textContent.trim();
      if (!label) return;
      const b = t.getBoundingClientRect();
      if (b.left < s.left - 0.5 || b.top < s.top - 0.5 || b.right > s.right + 0.5 || b.bottom > s.bottom + 0.5)
        problems.push(`${name}: text "${label}" cut by the figure's edge`);
    });
    svg.querySelectorAll('g.tick-labels').forEach(g => {
      for (const anchor of ['middle', 'end']) {
        const seen = new Set();
        g.querySelectorAll(`text[text-anchor="${anchor}"]`).forEach(t => {
          if (seen.has(t.textContent)) problems.push(`${name}: two ticks labelled "${t.textContent}"`);
          seen.add(t.textContent);
        });
      }
    });
    svg.querySelectorAll('g.legend').forEach(g => {
      const seen = new Map();
      g.querySelectorAll('rect').forEach(r => {
        const label = r.nextElementSibling ? r.nextElementSibling.textContent : '';
        const fill = r.getAttribute('fill');
        if (seen.has(fill)) problems.push(`${name}: legend entries "${seen.get(fill)}" and "${label}" share the colour ${fill}`);
        seen.set(fill, label);
      });
    });
  });
  if (document.documentElement.scrollWidth > pageWidth + 1)
    problems.push(`the page scrolls sideways (${document.documentElement.scrollWidth} > ${pageWidth} px)`);
  const pre = document.createElement('pre');
  pre.id = 'stplace-layout-check';
  pre.textContent = problems.join('\n');
  document.body.appendChild(pre);
})();
</script>
"""

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--disable-quic", "--hide-scrollbars"]


def decode_png(path):
    """(width, height, rows of RGB tuples) for 8-bit RGB/RGBA, non-interlaced PNGs."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, (depth, colour, interlace)
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = previous[i]
            c = previous[i - channels] if i >= channels else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        previous = line
    return width, height, rows, channels


class Verdicts:
    """Each check's line (ok / FAIL) and, at the end, the tally and the exit status."""

    def __init__(self):
        self.passed = self.failed = 0

    def __call__(self, ok, what):
        print(("ok   " if ok else "FAIL ") + what)
        self.passed, self.failed = self.passed + bool(ok), self.failed + (not ok)

    def exit_status(self):
        print(f"{self.passed} passed, {self.failed} failed")
        return 0 if self.failed == 0 else 1


def make_report(binary, problem, report, extra=()):
    subprocess.run([binary, "optimize", problem, "--max-evals", "60", "--set", "simulation.replications=3",
                    "--set", "simulation.duration_s=21600", *extra, "--report", report,
                    "--out", os.devnull], check=True)


def chromium(binary, work, *args):
    profile = os.path.join(work, "chromium-profile")
    return subprocess.run([binary, *CHROMIUM_FLAGS, "--user-data-dir=" + profile, *args],
                          check=True, capture_output=True, timeout=120, text=True).stdout


def screenshot_is_not_blank(chrome, report, work):
    png = os.path.join(work, "report.png")
    chromium(chrome, work, f"--window-size={WIDTH},4000", "--screenshot=" + png,
             "file://" + os.path.abspath(report))
    width, height, rows, channels = decode_png(png)
    colours, ink = set(), 0
    for y in range(0, height, 3):
        line = rows[y]
        for x in range(0, width, 3):
            r, g, b = line[x * channels], line[x * channels + 1], line[x * channels + 2]
            colours.add((r >> 3, g >> 3, b >> 3))
            ink += (r + g + b) < 720
    share = ink / ((height // 3 + 1) * (width // 3 + 1))
    print(f"screenshot {width}x{height}: {100 * share:.1f} % non-white, {len(colours)} colours")
    return share > 0.15 and len(colours) > 200


def layout_problems(chrome, report, work):
    """What the checking script found wrong with the page as the browser laid it out."""
    checked = report[:-5] + ".checked.html"
    text = open(report, encoding="utf-8").read()
    assert "</body>" in text, report
    open(checked, "w", encoding="utf-8").write(text.replace("</body>", LAYOUT_CHECK + "</body>"))
    dom = chromium(chrome, work, f"--window-size={WIDTH},4000", "--dump-dom",
                   "file://" + os.path.abspath(checked))
    found = re.search(r'<pre id="stplace-layout-check">(.*?)</pre>', dom, re.S)
    if found is None:
        return ["the checking script did not run"]
    return [line for line in html.unescape(found.group(1)).split("\n") if line]


def main():
    binary, chrome, problems, work = sys.argv[1:5]
    os.makedirs(work, exist_ok=True)
    verdict = Verdicts()

    default = os.path.join(work, "sso500_imager.html")
    make_report(binary, os.path.join(problems, "sso500_imager.json"), default)
    verdict(screenshot_is_not_blank(chrome, default, work), "the default report is not blank")

    cases = [(name, os.path.join(problems, name + ".json"), ()) for name in
             ("sso500_imager", "sso500_datasheet", "sso500_knowledge", "pushbroom_786_wing",
              "narrow_field_stars")]
    # A radiator's and a re-acquiring head's rows in one timeline legend.
    cases.append(("sso500_devices", os.path.join(problems, "sso500_devices.json"),
                  ("--set", "trackers.0.reacquisition_s=30")))
    # Nothing feasible: A_2 of 0.9999 is within its bound (so it is kept) but never met.
    cases.append(("nothing_feasible", os.path.join(problems, "sso500_imager.json"),
                  ("--set", 'constraints.min_at_least={"2":0.9999}')))
    for name, problem, extra in cases:
        report = os.path.join(work, name + ".html")
        make_report(binary, problem, report, extra)
        found = layout_problems(chrome, report, work)
        for problem_text in found:
            print("     " + name + ": " + problem_text)
        verdict(not found, f"{name}: every figure's text inside it, no sideways scroll, "
                           "distinct ticks and legend colours")
    page = open(os.path.join(work, "nothing_feasible.html"), encoding="utf-8").read()
    convergence = page[page.find("<h2>Convergence</h2>"):page.find("<h2>Outages</h2>")]
    verdict("No feasible placement in 60 evaluations" in convergence and "<svg" not in convergence,
            "nothing_feasible: the convergence section says so instead of an empty chart")
    verdict("need not sit on a bright spot" in page,
            "nothing_feasible: the gain maps' caption does not promise a bright spot")
    return verdict.exit_status()


if __name__ == "__main__":
    sys.exit(main())
