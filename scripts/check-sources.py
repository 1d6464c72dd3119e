#!/usr/bin/env python3
"""Every source file is named in a CMakeLists.txt, and no CMakeLists.txt globs.

Each folder's CMakeLists.txt lists its sources (docs/STYLE.md); a file left out of the list
would silently not be built (a test file: not run). Fails, naming the file, when a .cpp/.cu/.c
of the tree appears in no CMakeLists.txt of its folder or a folder above it (or, by its path from
the repository root, in any CMakeLists.txt), or when a CMake file uses file(GLOB).
Run from anywhere: `python3 scripts/check-sources.py`.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
SUFFIXES = {".cpp", ".cu", ".c", ".cc"}
SKIP = {"data", "docs", "out", "device"}


def skipped(rel: pathlib.PurePath) -> bool:
    top = rel.parts[0]
    return top.startswith("build") or top.startswith(".") or top in SKIP


def main() -> int:
    lists = {}
    for path in ROOT.rglob("CMakeLists.txt"):
        rel = path.relative_to(ROOT)
        if len(rel.parts) > 1 and skipped(rel):
            continue
        # Comments do not count: a file named only in a comment is not built.
        lists[path.parent] = re.sub(r"#[^\n]*", "", path.read_text())
    problems = []
    cmake_files = list(lists) + [p for p in (ROOT / "cmake").glob("*.cmake")]
    for folder in cmake_files:
        path = folder / "CMakeLists.txt" if folder.is_dir() else folder
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if re.search(r"file\s*\(\s*GLOB", line.split("#", 1)[0], re.IGNORECASE):
                problems.append(f"{path.relative_to(ROOT)}:{number}: file(GLOB): list the sources")
    everything = "\n".join(lists.values())
    for path in sorted(ROOT.rglob("*")):
        if path.suffix not in SUFFIXES or not path.is_file():
            continue
        rel = path.relative_to(ROOT)
        if skipped(rel):
            continue
        if re.search(rf"(^|[\s/]){re.escape(rel.as_posix())}(\s|\)|$)", everything, re.M):
            continue
        found = False
        for folder in [path.parent, *path.parent.parents]:
            text = lists.get(folder)
            if text is None:
                if folder == ROOT:
                    break
                continue
            for token in re.findall(r"[\w${}./-]+", text):
                name = token.rsplit("/", 1)[-1]
                if name == path.name:
                    found = True
                elif "${" in name:
                    pattern = re.escape(name)
                    pattern = re.sub(r"\\\$\\\{\w+\\\}", r"[A-Za-z0-9_]+", pattern)
                    found = re.fullmatch(pattern, path.name) is not None
                if found:
                    break
            if found or folder == ROOT:
                break
        if not found:
            problems.append(f"{rel}: named in no CMakeLists.txt (list it beside its folder's sources)")
    for p in problems:
        print(p)
    print(f"check-sources: {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
