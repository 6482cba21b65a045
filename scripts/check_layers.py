#!/usr/bin/env python3
"""The layering check: every project include points down (or sideways inside a layer), and no
source file is longer than the limit. Run by CTest (test `Layers.IncludesPointDown`) and by hand:

    scripts/check_layers.py [ROOT]

Layers, lowest first (docs/architecture.md). A layer may include itself and any layer below it
that it is listed with; nothing may include a layer above it.
"""
import os
import re
import sys

# Each layer with the layers it may include (besides itself).
ALLOWED = {
    "core": set(),
    "scenedesc": {"core"},
    "sceneformat": {"core", "scenedesc"},
    "engine": {"core", "scenedesc"},
    "experiments": {"core", "scenedesc", "sceneformat", "engine"},
    "jobs": {"core", "scenedesc", "sceneformat", "engine", "experiments"},
    "server": {"core", "scenedesc", "sceneformat", "engine", "experiments", "jobs"},
    "cli": {"core", "scenedesc", "sceneformat", "engine", "experiments", "jobs", "server"},
}
# Inside the engine, the same rule between its folders: photon maps below grouping and the
# integrators, the integrators' entry point (engine/render.h) above everything else.
ENGINE_ALLOWED = {
    "spectral": set(),
    "materials": {"spectral"},
    "lights": {"spectral", "materials"},
    "camera": set(),
    "scene": {"spectral", "materials", "lights", "camera"},
    "output": {"control"},
    "photon_map": {"spectral", "materials", "lights", "camera", "scene", "control"},
    "grouping": {"spectral", "materials", "lights", "camera", "scene", "photon_map", "control"},
    "integrators": {"spectral", "materials", "lights", "camera", "scene", "photon_map",
                    "grouping", "control", "output", "progressive"},
    "progressive": {"control"},  # engine/progressive/: passes, their mean and error, when to stop
    "control": set(),  # engine/render_control.h
    "memory": {"photon_map", "lights"},  # engine/memory_estimate.*: record and map sizes
    "render": None,  # engine/render.* may include all of the engine
}
MAX_LINES = 600
SOURCE_DIRS = ["core", "scenedesc", "sceneformat", "engine", "experiments", "jobs", "server",
               "cli", "benchmarks", "tests", "fuzz"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def engine_part(rel):
    parts = rel.split("/")
    if len(parts) > 2:
        return parts[1]
    name = parts[1]
    if name.startswith("render_control"):
        return "control"
    if name.startswith("memory_estimate"):
        return "memory"
    if name.startswith("render"):
        return "render"
    return name


def check(root):
    problems = []
    for top in SOURCE_DIRS:
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            for f in files:
                if not f.endswith((".h", ".cpp", ".in")):
                    continue
                path = os.path.join(dirpath, f)
                rel = os.path.relpath(path, root)
                with open(path, encoding="utf-8") as fh:
                    lines = fh.readlines()
                if len(lines) > MAX_LINES:
                    problems.append(f"{rel}: {len(lines)} lines (at most {MAX_LINES})")
                if top not in ALLOWED:
                    continue  # tests, benchmarks and fuzz targets sit on top of everything
                for n, line in enumerate(lines, 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    target = m.group(1)
                    layer = target.split("/")[0]
                    if layer not in ALLOWED:
                        problems.append(f"{rel}:{n}: includes {target}, which is in no layer")
                    elif layer != top and layer not in ALLOWED[top]:
                        problems.append(f"{rel}:{n}: {top} includes {target} ({layer} is above it)")
                    elif layer == top == "engine":
                        a, b = engine_part(rel), engine_part(target)
                        allowed = ENGINE_ALLOWED.get(a, set())
                        if a != b and allowed is not None and b not in allowed:
                            problems.append(f"{rel}:{n}: engine/{a} includes {target} "
                                            f"(engine/{b} is not below it)")
    return problems


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    problems = check(os.path.abspath(root))
    for p in problems:
        print(p)
    print(f"layers: {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
