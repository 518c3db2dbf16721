#!/usr/bin/python3
"""The layering the build relies on, checked on every source file: a library includes only its
own headers and those of the layers below it (core < profiles < geometry < printer < output <
daemon < tools), and CGAL only in geometry/cgal/ (its compile options and time stay there).
Prints each offending include as FILE:LINE: ... and exits 1 if there is one."""
import pathlib
import re
import sys

LAYERS = ["core", "profiles", "geometry", "printer", "output", "daemon", "tools"]
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')


def main(root):
    root = pathlib.Path(root)
    problems = []
    checked = 0
    for rank, layer in enumerate(LAYERS):
        allowed = set(LAYERS[: rank + 1])
        for path in sorted((root / layer).rglob("*")):
            if path.suffix not in (".cpp", ".hpp"):
                continue
            checked += 1
            relative = path.relative_to(root)
            for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                match = INCLUDE.match(line)
                if not match:
                    continue
                header = match.group(1)
                top = header.split("/", 1)[0]
                if top in LAYERS and top not in allowed:
                    problems.append(f"{relative}:{number}: {layer} includes {header}, a layer "
                                    f"above it ({' < '.join(LAYERS)})")
                if top == "CGAL" and relative.parts[:2] != ("geometry", "cgal"):
                    problems.append(f"{relative}:{number}: CGAL outside geometry/cgal/: {header}")
    for problem in problems:
        print(problem)
    print(f"{checked} files checked, {len(problems)} includes against the layering")
    return 1 if problems or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))
