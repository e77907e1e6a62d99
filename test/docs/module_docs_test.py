#!/usr/bin/env python3
"""The README's module table is true to the code (issue 15: "documentation true to the code").

Every library module under src/trailpatch has a row in README "Layout" naming exactly the
trailpatch modules it links (its CMakeLists' PUBLIC_DEPS and PRIVATE_DEPS), and a README.md in its
folder. Run by ctest (test/CMakeLists.txt) with the repository root as its argument.
"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
src = root / "src" / "trailpatch"


def cmake_modules():
    """{module folder: set of trailpatch module folders it links}, from the CMakeLists."""
    target_dir = {}
    deps = {}
    for cm in sorted(src.glob("*/CMakeLists.txt")):
        text = re.sub(r"#[^\n]*", "", cm.read_text())
        for m in re.finditer(r"trailpatch_add_library\(\s*(\w+)(.*?)\)", text, re.S):
            target_dir[m.group(1)] = cm.parent.name
            deps[m.group(1)] = set(re.findall(r"\btrailpatch_\w+", m.group(2)))
    modules = {}
    for target, folder in target_dir.items():
        linked = {target_dir[d] for d in deps[target] if d in target_dir} - {folder}
        modules.setdefault(folder, set()).update(linked)
    return modules


def readme_rows():
    """{module folder: set of modules named in its "depends on" cell}."""
    text = (root / "README.md").read_text()
    layout = text.split("## Layout", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in layout.splitlines():
        m = re.match(r"\|\s*`src/trailpatch/(\w+)`\s*\|([^|]*)\|", line)
        if m:
            rows[m.group(1)] = set(re.findall(r"`(\w+)`", m.group(2)))
    return rows


def main():
    modules, rows, errors = cmake_modules(), readme_rows(), []
    for folder, linked in sorted(modules.items()):
        if folder not in rows:
            errors.append(f"README.md Layout: no row for src/trailpatch/{folder}")
        elif rows[folder] != linked:
            errors.append(f"README.md Layout: src/trailpatch/{folder} depends on "
                          f"{sorted(linked)} (CMakeLists.txt), the table says {sorted(rows[folder])}")
        if not (src / folder / "README.md").is_file():
            errors.append(f"src/trailpatch/{folder}: no README.md naming what it does")
    for folder in sorted(set(rows) - set(modules)):
        errors.append(f"README.md Layout: src/trailpatch/{folder} is not a module")
    for e in errors:
        print(e)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
