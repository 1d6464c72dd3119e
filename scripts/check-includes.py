#!/usr/bin/env python3
"""The include rule of docs/ARCHITECTURE.md §6: a stage includes only the stages upstream of it.

Reads every `#include "stage/..."` line of the project's sources and fails, naming file and line,
when a folder includes one it may not. Run from anywhere: `python3 scripts/check-includes.py`.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent

# Who may include whom. Every source folder must be listed; tools and tests may include any stage
# (but nothing includes tests except tests).
STAGES = {
    "core": set(),
    "io": {"core"},
    "db": {"core"},
    "partition": {"core"},
    "synth": {"core", "io"},
    "pipeline": {"core", "io", "db", "partition", "synth"},
    "merge": {"core", "io", "db", "partition", "pipeline", "synth"},
    # The renderer reads the database only: never the volume readers (and their libraries).
    "render": {"core", "db"},
    "viewer": {"core", "db", "render"},
    "accuracy": {"core", "io", "db", "partition", "pipeline", "merge", "render", "synth"},
}
TOOLS = {"app", "bench", "fuzz", "python"}
ANY = set(STAGES) | TOOLS
for tool in TOOLS:
    STAGES[tool] = ANY - {tool} - {"app", "bench", "fuzz", "python"} | {"viewer", "accuracy"}
STAGES["tests"] = ANY | {"tests"}

INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/')
SUFFIXES = {".h", ".cpp", ".cu", ".cuh", ".hpp", ".cc"}


def main() -> int:
    problems = []
    for path in sorted(ROOT.rglob("*")):
        if path.suffix not in SUFFIXES or not path.is_file():
            continue
        rel = path.relative_to(ROOT)
        folder = rel.parts[0]
        if folder.startswith("build") or folder.startswith(".") or folder in ("device", "out"):
            continue
        if folder not in STAGES:
            problems.append(f"{rel}: folder '{folder}' has no entry in scripts/check-includes.py")
            continue
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            target = match.group(1)
            if target == folder or target not in ANY | {"tests"}:
                continue
            if target not in STAGES[folder]:
                problems.append(f"{rel}:{number}: '{folder}' may not include '{target}/' ({line.strip()})")
    for p in problems:
        print(p)
    print(f"check-includes: {len(problems)} violation(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
