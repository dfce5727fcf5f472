#!/usr/bin/env python3
"""Fails when a layer includes a layer above it, or a boundary is crossed.

The layers, lowest first (docs/architecture.md); a layer may include itself and
those it lists:

    core        -
    model       core
    simulation  model, core
    optimizer   core                 (NLopt; knows no orbits)
    problem     simulation, model, optimizer, core
    search      problem, simulation, model, optimizer, core
    output      search, problem, simulation, model, optimizer, core
    app         output and below (the use cases: run, then hand to output to write)
    cli         everything
    python      everything (the Python module, a front end like cli)

Also: CGAL only in src/problem/region.cpp and src/model/structure/structure.cpp, NLopt only in src/optimizer/,
MPI (mpi.h) only in src/cli/mpi_sweep.cpp, pybind11 only in src/python/,
Eigen and CGAL in no public header, and a layer's private headers (those under
src/<layer>/, such as the kernels' src/model/kernels/) only inside that layer.

Inside the model layer the domains are ordered the same way (docs/architecture.md):

    (model/ itself: constants, vec3, rng)   -
    environment   time, Sun, Moon, relays
    dynamics      orbit, attitude, slews, the flight and its history: environment
    sensors       trackers, devices, accuracy: dynamics, environment
    kernels       the trackers' tests on a history: sensors, dynamics, environment
    structure     the spacecraft's mesh (CGAL): none

Run: check_layers.py REPOSITORY_ROOT  (exit 0: clean; 1: the violations, one a line)
"""
import pathlib
import re
import sys

ALLOWED = {
    "core": set(),
    "model": {"core"},
    "simulation": {"model", "core"},
    "optimizer": {"core"},
    "problem": {"simulation", "model", "optimizer", "core"},
    "search": {"problem", "simulation", "model", "optimizer", "core"},
    "output": {"search", "problem", "simulation", "model", "optimizer", "core"},
    "app": {"output", "search", "problem", "simulation", "model", "optimizer", "core"},
    "cli": {"app", "output", "search", "problem", "simulation", "model", "optimizer", "core"},
    "python": {"app", "output", "search", "problem", "simulation", "model", "optimizer", "core"},
}
MODEL_DOMAINS = {
    "": set(),
    "environment": set(),
    "dynamics": {"environment"},
    "sensors": {"dynamics", "environment"},
    "kernels": {"sensors", "dynamics", "environment"},
    "structure": set(),
}
CGAL_FILES = ("src/problem/region.cpp", "src/model/structure/structure.cpp")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)


def layer_of(path: pathlib.Path, root: pathlib.Path):
    rel = path.relative_to(root).parts
    if rel[0] == "src" and len(rel) > 2:
        return rel[1]
    if rel[:2] == ("include", "stplace") and len(rel) > 3:
        return rel[2]
    return None


def model_domain(parts):
    """The model domain of a path's parts after its layer folder ("" at the top of model/)."""
    return parts[0] if len(parts) > 1 else ""


def domain_violations(rel: str, included: str):
    """A model file including a model domain above its own."""
    parts = rel.split("/")
    own = parts[2:] if parts[0] == "src" else parts[3:]
    m = re.match(r"(?:stplace/)?model/(.+)", included)
    if not m:
        return
    domain, target = model_domain(own), model_domain(m.group(1).split("/"))
    if domain not in MODEL_DOMAINS:
        yield f"{rel}: unknown model domain '{domain}' (add it to MODEL_DOMAINS)"
    elif target not in MODEL_DOMAINS:
        yield f"{rel}: includes {included} from an unknown model domain '{target}'"
    elif target and target != domain and target not in MODEL_DOMAINS[domain]:
        yield (f"{rel}: the model domain {domain or 'model/'} includes {included} from the "
               f"{target} domain above it")


def violations(root: pathlib.Path):
    files = [p for d in ("src", "include") for p in (root / d).rglob("*")
             if p.suffix in (".cpp", ".hpp", ".in")]
    for path in sorted(files):
        layer = layer_of(path, root)
        rel = path.relative_to(root).as_posix()
        if layer is None:
            yield f"{rel}: not inside a layer's folder"
            continue
        if layer not in ALLOWED:
            yield f"{rel}: unknown layer '{layer}' (add it to tests/architecture/check_layers.py)"
            continue
        text = path.read_text(encoding="utf-8")
        for included in INCLUDE.findall(text):
            if layer == "model":
                yield from domain_violations(rel, included)
            m = re.match(r"stplace/([a-z_]+)/", included) or re.match(r"([a-z_]+)/", included)
            target = m.group(1) if m else None
            if target in ALLOWED and target != layer and target not in ALLOWED[layer]:
                yield f"{rel}: the {layer} layer includes {included} from the {target} layer above it"
            if included.startswith("CGAL/") and rel not in CGAL_FILES:
                yield f"{rel}: includes {included}; CGAL belongs in {' and '.join(CGAL_FILES)} alone"
            if included == "mpi.h" and rel != "src/cli/mpi_sweep.cpp":
                yield f"{rel}: includes mpi.h; MPI belongs in src/cli/mpi_sweep.cpp alone"
            if included.startswith("pybind11/") and not rel.startswith("src/python/"):
                yield f"{rel}: includes {included}; pybind11 belongs in src/python/ alone"
            if included.startswith("nlopt") and not rel.startswith("src/optimizer/"):
                yield f"{rel}: includes {included}; NLopt belongs in src/optimizer/ alone"
            if rel.startswith("include/") and (included.startswith("Eigen/")
                                               or included.startswith("CGAL/")):
                yield f"{rel}: a public header includes {included}"
            private = re.match(r"([a-z_]+)/", included)
            if private and private.group(1) in ALLOWED and private.group(1) != layer:
                yield (f"{rel}: includes {included}, a private header of the {private.group(1)} "
                       f"layer (src/{private.group(1)}/): make it public under "
                       f"include/stplace/{private.group(1)}/ or keep its use inside that layer")


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    found = list(violations(root))
    for line in found:
        print(line)
    print(f"architecture: {len(found)} violation(s)")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
