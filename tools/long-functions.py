#!/usr/bin/env python3
"""Lists the functions of crates/*/src longer than a limit (default 120 lines).

A function runs from its `fn` line to the line of the brace that closes its
body (braces in strings, chars and comments are skipped). Tests (`tests.rs`,
`#[cfg(test)]` modules) are left out.

    tools/long-functions.py [LIMIT] [ROOT …]
"""

import re
import sys
from pathlib import Path

FN = re.compile(r"^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(\w+)")


def strip(line, state):
    """The line without strings, chars and comments; state carries block comments."""
    out, i = [], 0
    while i < len(line):
        if state["block"]:
            j = line.find("*/", i)
            if j < 0:
                return "".join(out)
            state["block"], i = False, j + 2
        elif line.startswith("//", i):
            break
        elif line.startswith("/*", i):
            state["block"], i = True, i + 2
        elif line[i] == '"':
            j = i + 1
            while j < len(line) and line[j] != '"':
                j += 2 if line[j] == "\\" else 1
            i = j + 1
        elif re.match(r"'(\\.|[^\\'])'", line[i:]):
            i += len(re.match(r"'(\\.|[^\\'])'", line[i:]).group(0))
        else:
            out.append(line[i])
            i += 1
    return "".join(out)


def functions(path):
    lines = path.read_text().split("\n")
    state = {"block": False}
    code = [strip(l, state) for l in lines]
    found, test_from = [], None
    for k, l in enumerate(lines):
        if re.match(r"\s*#\[cfg\(test\)\]", l):
            test_from = k
            break
    for k, l in enumerate(code):
        if test_from is not None and k >= test_from:
            break
        m = FN.match(l)
        if not m:
            continue
        depth, opened = 0, False
        for e in range(k, len(code)):
            for ch in code[e]:
                if ch == "{":
                    depth, opened = depth + 1, True
                elif ch == "}":
                    depth -= 1
                elif ch == ";" and not opened and depth == 0:
                    break
            else:
                if opened and depth == 0:
                    found.append((e - k + 1, m.group(6), k + 1))
                    break
                continue
            break
    return found


def main():
    args = sys.argv[1:]
    limit = int(args.pop(0)) if args and args[0].isdigit() else 120
    roots = [Path(a) for a in args] or sorted(Path("crates").glob("*/src"))
    rows = []
    for root in roots:
        for f in sorted(root.rglob("*.rs")):
            if f.name == "tests.rs" or "tests" in f.parts:
                continue
            rows += [(n, f"{f}:{line}", name) for n, name, line in functions(f) if n > limit]
    for n, where, name in sorted(rows, reverse=True):
        print(f"{n:5}  {name:<32} {where}")
    print(f"{len(rows)} function(s) over {limit} lines")


if __name__ == "__main__":
    main()
