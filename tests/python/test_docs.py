"""docs/python.md runs: every ```python block, in order, in one namespace, from a
scratch folder that sees the source tree's problems/ (so the figures land there)."""
import os
import pathlib
import re

from conftest import ROOT


def python_blocks(markdown: str):
    return re.findall(r"^```python\n(.*?)^```", markdown, flags=re.S | re.M)


def test_the_python_walkthrough_runs(tmp_path, monkeypatch):
    blocks = python_blocks((ROOT / "docs" / "python.md").read_text())
    assert len(blocks) >= 6
    (tmp_path / "problems").symlink_to(ROOT / "problems")
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "docs_python"}
    for i, code in enumerate(blocks):
        exec(compile(code, f"docs/python.md block {i + 1}", "exec"), namespace)
    assert (tmp_path / "ltan_sweep.png").stat().st_size > 10000
    assert (tmp_path / "st1_map.png").stat().st_size > 5000
    # The sweep found something to plot: five LTANs, every T_rel a fraction.
    assert namespace["t_rel"].shape == (5, 3)
    assert ((namespace["t_rel"] >= 0) & (namespace["t_rel"] <= 1)).all()
    # An image written by hand for the page would be overwritten by the test's own:
    # copy it when asked (STPLACE_UPDATE_DOC_IMAGES=1 scripts/test -R python).
    if os.environ.get("STPLACE_UPDATE_DOC_IMAGES") == "1":
        target = ROOT / "docs" / "images" / "python_ltan_sweep.png"
        target.write_bytes((tmp_path / "ltan_sweep.png").read_bytes())
