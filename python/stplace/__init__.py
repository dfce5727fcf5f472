"""stplace: where to point the star trackers of an Earth-observation satellite.

The library behind the ``stplace`` command line, for Python::

    import stplace
    p = stplace.load("problems/sso500_imager.json", set={"orbit.ltan_h": 6.0})
    r = p.evaluate()                 # the same dict as `stplace evaluate --json`
    r["trackers"][0]["t_rel"]

Every result is the command line's ``--json`` document as plain Python objects
(dicts, lists, floats), the same names and the same numbers bit for bit; maps and
timelines are NumPy arrays. Walk-through: docs/python.md.
"""
from __future__ import annotations

import json as _json
import os as _os
import warnings as _warnings
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence, Tuple, Union

from . import _stplace

__version__ = _stplace.__version__
__all__ = ["load", "sweep", "Problem", "InputError", "Interrupted", "ProblemWarning",
           "__version__"]

InputError = _stplace.InputError
InputError.__module__ = "stplace"


class ProblemWarning(UserWarning):
    """A problem that is valid but almost surely not meant (what the command line says
    as ``stplace: warning:``); ``strict=True`` refuses it instead."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C stopped :meth:`Problem.optimize` or :func:`sweep`, cleanly: ``result`` holds
    the best placement found so far (``result["interrupted"]`` is True), or the sweep's
    cases done so far (rerun it to resume)."""

    def __init__(self, result: dict,
                 message: str = "optimisation interrupted; the best placement so far is in .result"):
        super().__init__(message)
        self.result = result


def _number(name: str, value, lo: float, hi: float, *, integer: bool = False, note: str = ""):
    """value as a float (an int when ``integer``), refused like the command line's option
    of the same name: ``cache_mib: must be in [0, 1e+07], got -5``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__}")
    if integer and not float(value).is_integer():
        raise ValueError(f"{name}: expected a whole number, got {value!r}")
    if not lo <= value <= hi:  # NaN fails both comparisons
        span = f"at least {lo:g}" if hi == float("inf") else f"in [{lo:g}, {hi:g}]"
        raise ValueError(f"{name}: must be {span}{note}, got {value!r}")
    return int(value) if integer else float(value)


def _threads(value) -> int:
    return _number("threads", value, 0, 1024, integer=True, note=" (0: every core)")


Source = Union[str, "_os.PathLike[str]", Mapping[str, Any]]


def _assignments(overrides) -> list:
    """{key: value} (value any JSON-able object) or ["key=JSON", ...] as --set strings."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        return [f"{key}={_json.dumps(value)}" for key, value in overrides.items()]
    if isinstance(overrides, str):
        raise TypeError('set= takes a dict {"key.path": value} or a list of "key.path=VALUE" strings')
    return [str(a) for a in overrides]


def _read_source(source, caller: str):
    """(text, name in messages, folder of relative paths) of a path, JSON text or a dict."""
    if isinstance(source, Mapping):
        return _json.dumps(source), "<dict>", ""
    if isinstance(source, str) and source.lstrip().startswith("{"):
        return source, "<text>", ""
    if isinstance(source, (str, _os.PathLike)):
        name = _os.fspath(source)
        return _stplace.read_text_file(name), name, _os.path.dirname(name)
    raise TypeError(f"{caller}() takes a path, JSON text or a dict, not {type(source).__name__}")


def load(source: Source, set=None, *, strict: bool = False,
         base_directory: Optional[str] = None, max_steps: Optional[float] = None) -> "Problem":
    """Loads and validates a problem.

    source: a problem file's path, its JSON text (a string starting with ``{``), or a dict.
    set: overrides like ``--set``, as ``{"orbit.ltan_h": 6.0}`` or ``["orbit.ltan_h=6.0"]``.
    strict: refuse a problem with warnings (``--strict``); otherwise each is a
      :class:`ProblemWarning`.
    base_directory: where relative paths in the problem (``spacecraft.mesh``) start; by
      default the file's folder, or the working directory for text and dicts.
    max_steps: the guard on steps x replications (``--max-steps``, default 4e9).
    Raises :class:`InputError` (with ``key_path``) for anything invalid.
    """
    text, name, folder = _read_source(source, "load")
    if base_directory is not None:
        folder = _os.fspath(base_directory)
    steps = 0.0 if max_steps is None else _number("max_steps", max_steps, 1, float("inf"))
    return Problem(text, name, _assignments(set), folder, bool(strict), steps)


def sweep(source: Source, out: str, *, threads: int = 0) -> dict:
    """``stplace sweep SWEEP --out OUT`` (docs/sweeps.md): runs every case ``out`` does not
    hold yet and writes its files there; returns ``{"summary": ..., "cases": [...]}``,
    the summary.json document and every case's record (sorted by case).

    source: a sweep file's path, its JSON text, or a dict (its ``problem`` path is then
    taken from the working directory). Ctrl-C stops after the case under way and raises
    :class:`Interrupted` with the same dict as ``result``; rerun to resume.
    """
    text, name, folder = _read_source(source, "sweep")
    summary, cases, interrupted = _stplace.sweep(text, name, folder, _os.fspath(out),
                                                 _threads(threads))
    result = {"summary": summary, "cases": cases}
    if interrupted:
        raise Interrupted(result, "sweep interrupted; the cases done so far are in .result "
                                  "and in the folder (rerun to resume)")
    return result


class Problem:
    """A loaded problem. Every method computes on the library with the GIL released;
    ``threads`` is ``--threads`` (0: every core; the result is the same for any number)."""

    def __init__(self, text: str, source: str, overrides: list, base_directory: str,
                 strict: bool, max_steps: float):
        self._args = (text, source, list(overrides), base_directory, strict, max_steps)
        self._p = _stplace.load(text, source, list(overrides), base_directory, strict, max_steps)
        for w in self._p.warnings:
            _warnings.warn(w, ProblemWarning, stacklevel=3)

    # A Problem is its source text and overrides: it pickles as them and is rebuilt from
    # them (the mesh and CCSDS files are read again, from the same paths), so it can go to
    # a process pool; a copy is the same problem loaded again.
    def __getstate__(self):
        return self._args

    def __setstate__(self, args):
        self._args = tuple(args)
        self._p = _stplace.load(*self._args)

    def __copy__(self) -> "Problem":
        return self

    def __deepcopy__(self, memo) -> "Problem":
        copy = Problem.__new__(Problem)
        copy.__setstate__(self._args)
        return copy

    def with_set(self, set) -> "Problem":
        """The same problem with more overrides (applied after the ones it has)."""
        text, source, overrides, folder, strict, max_steps = self._args
        return Problem(text, source, overrides + _assignments(set), folder, strict, max_steps)

    @property
    def source(self) -> str:
        return self._args[1]

    @property
    def overrides(self) -> list:
        return list(self._args[2])

    @property
    def tracker_names(self) -> list:
        return self._p.tracker_names

    @property
    def warnings(self) -> list:
        return self._p.warnings

    @property
    def notes(self) -> list:
        return self._p.notes

    @property
    def document(self) -> dict:
        """The user's document with the overrides applied (not resolved)."""
        return self._p.document

    def resolved(self) -> dict:
        """The problem with every default filled in (``check --resolved``)."""
        return self._p.resolved()

    def check(self, resolved: bool = False) -> dict:
        """``check --json``: the derived orbit, the trackers, the slews."""
        return self._p.check(resolved)

    def evaluate(self, *, threads: int = 0, reference: bool = False) -> dict:
        """``evaluate --json``: T_rel and the joint measures of the file's placement."""
        result, seen = self._p.evaluate(bool(reference), _threads(threads))
        for w in seen:
            _warnings.warn(w, ProblemWarning, stacklevel=2)
        return result

    def map(self, tracker: str = "", *, what: str = "t_rel", grid_deg: float = 5.0,
            az_deg: Optional[Tuple[float, float]] = None,
            el_deg: Optional[Tuple[float, float]] = None, gain_term: str = "",
            threads: int = 0, svg: Optional[str] = None,
            levels: Optional[Sequence[float]] = None, device: str = "") -> dict:
        """``map --json`` with NumPy arrays: ``az_deg`` and ``el_deg`` are the axes, each
        layer (``t_rel``, ``sun_blinded``, ``earth_blocked``, and where they apply
        ``moon_blinded``, ``gain``, ``obstructed``) a 2-D array indexed ``[i_el, i_az]``,
        so ``pcolormesh(m["az_deg"], m["el_deg"], m["t_rel"])`` draws it. ``svg``: also
        write the SVG map of layer ``what`` there (``map --svg``). ``device``: map that
        device's fields over its mounting directions instead (``map --device``; ``what``
        one of its fields, default the first)."""
        grid_deg = _number("grid_deg", grid_deg, 1e-9, 180)
        return self._p.map(tracker, what, gain_term, grid_deg,
                           None if az_deg is None else tuple(map(float, az_deg)),
                           None if el_deg is None else tuple(map(float, el_deg)),
                           _threads(threads), "" if svg is None else _os.fspath(svg),
                           None if levels is None else [float(v) for v in levels], device)

    def timeline(self, *, svg: Optional[str] = None, orbits: float = 3.0,
                 oem: Optional[str] = None, aem: Optional[str] = None) -> dict:
        """The first replication step by step (``timeline``) as ``{column: array}``:
        numbers as float64, the attitude mode as str. ``svg``: also write the strip of
        the first ``orbits`` orbits there; ``oem``, ``aem``: also write the orbit and the
        attitude as CCSDS messages (``timeline --oem``, ``--aem``)."""
        path = lambda p: "" if p is None else _os.fspath(p)
        return self._p.timeline(path(svg), _number("orbits", orbits, 0.01, 1000), path(oem),
                                path(aem))

    def intervals(self) -> dict:
        """``intervals --json``: every blinded and outage interval of the first replication,
        per head, for the heads together and per radiator and relay antenna, with a summary
        per subject and cause (count, total_s, longest_s)."""
        return self._p.intervals()

    def draw(self) -> str:
        """The spacecraft from its mesh with the trackers' cones (``draw``), SVG text."""
        return self._p.draw()

    def optimize(self, *, algorithm: str = "", max_evals: int = 0, starts: int = 0,
                 seed: int = -1, threads: int = 0,
                 progress: Optional[Callable[[int, int, Optional[float]], Any]] = None,
                 progress_interval_s: float = 0.25, cache_mib: float = 4096.0,
                 report: Optional[str] = None, save_problem: Optional[str] = None,
                 requirement_costs: bool = False) -> dict:
        """``optimize --json``: searches the free trackers' az/el.

        algorithm, max_evals, starts, seed: ``--algorithm`` ... ``--seed`` (they override
          the file's optimizer block and are recorded as overrides).
        progress: called as ``progress(evaluations, max_evals, best_objective)`` (None
          before a feasible point) at most every ``progress_interval_s`` and at the end;
          an exception it raises stops the search and propagates.
        report: also write the HTML study report there (``--report``).
        save_problem: also write your document with only the free trackers' angles
          changed to the best placement there (``--save-problem``); ``stplace.load`` it.
        requirement_costs: after the search, run it again once per requirement with that
          one relaxed, and give each one's cost to the objective under
          ``result["requirement_costs"]`` (``--requirement-costs``).
        Ctrl-C stops the search cleanly and raises
        :class:`Interrupted`, whose ``result`` holds the best placement so far.
        """
        inf = float("inf")
        max_evals = 0 if max_evals == 0 else _number("max_evals", max_evals, 1, inf, integer=True)
        starts = 0 if starts == 0 else _number("starts", starts, 1, inf, integer=True)
        seed = -1 if seed == -1 else _number("seed", seed, 0, 2.0 ** 62, integer=True)
        interval = _number("progress_interval_s", progress_interval_s, 0, inf)
        cache = _number("cache_mib", cache_mib, 0, 1e7)
        if progress is not None and not callable(progress):
            raise TypeError(f"progress: expected a callable, got {type(progress).__name__}")
        if not isinstance(requirement_costs, bool):
            raise TypeError("requirement_costs: expected True or False, got "
                            f"{type(requirement_costs).__name__}")
        extra = _stplace.optimizer_overrides(algorithm, max_evals, starts, seed)
        problem = self.with_set(extra) if extra else self
        result, interrupted = problem._p.optimize(
            _threads(threads), progress, interval, cache,
            "" if report is None else _os.fspath(report),
            "" if save_problem is None else _os.fspath(save_problem),
            bool(requirement_costs))
        if interrupted:
            raise Interrupted(result)
        return result

    def __repr__(self) -> str:
        return (f"<stplace.Problem {self.source!r}, trackers {', '.join(self.tracker_names)}"
                + (f", overrides {self.overrides}" if self.overrides else "") + ">")
