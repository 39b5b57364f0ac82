#!/usr/bin/env python3
"""Lists the module dependency cycles of the workspace's library crates.

A module is a file of a crate's `src/` (`a/mod.rs` and `a.rs` are module `a`).
Module M depends on module N when M names a path `crate::N::…` or `super::…`
that resolves to N (in a `use` or inline); a path resolves to the longest module
prefix that exists. Edges between a module and its own ancestors or
descendants are left out (a parent declares and re-exports its children; a
child may read its parent). Prints each strongly connected component of more
than one module with the edges inside it, and exits 1 when there is one.

    tools/module-cycles.py [CRATE_DIR …]   (default: every crates/*/ with src/lib.rs)
"""

import re
import sys
from pathlib import Path

PATH = re.compile(r"\b(crate|super)((?:::\w+)+|::\{)")
USE = re.compile(r"\buse\s+(crate|super)::([^;]+);", re.S)


def modules(src):
    """Module path (tuple) of every .rs file under src."""
    out = {}
    for f in src.rglob("*.rs"):
        parts = list(f.relative_to(src).with_suffix("").parts)
        if parts[-1] in ("lib", "main", "mod"):
            parts = parts[:-1]
        out[tuple(parts)] = f
    return out


def expand(tree):
    """`a::{b, c::{d, e}}` → ["a::b", "a::c::d", "a::c::e"]."""
    tree = re.sub(r"\s+", "", re.sub(r"\s+as\s+\w+", "", tree))
    if "{" not in tree:
        return [tree]
    head, rest = tree.split("{", 1)
    body = rest[: rest.rfind("}")]
    depth, start, items = 0, 0, []
    for i, ch in enumerate(body + ","):
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(body[start:i])
            start = i + 1
    return [p for item in items if item for p in expand(head + item)]


def resolve(path, mods):
    """The longest existing module prefix of path (a tuple), or None for the root."""
    for k in range(len(path), 0, -1):
        if tuple(path[:k]) in mods:
            return tuple(path[:k])
    return None


def references(text, here, mods):
    """The modules a file's text names."""
    found = set()
    base_of = lambda kw: () if kw == "crate" else here[:-1]
    for m in USE.finditer(text):
        for p in expand(m.group(2)):
            segs = [s for s in p.split("::") if s and s != "self" and not s.startswith("*")]
            target = resolve(list(base_of(m.group(1))) + segs, mods)
            if target is not None:
                found.add(target)
    for m in PATH.finditer(USE.sub("", text)):
        segs = [s for s in m.group(2).split("::") if s and s != "{"]
        target = resolve(list(base_of(m.group(1))) + segs, mods)
        if target is not None:
            found.add(target)
    return found


def related(a, b):
    return a[: len(b)] == b or b[: len(a)] == a


def sccs(nodes, edges):
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def crate_cycles(crate):
    src = crate / "src"
    mods = modules(src)
    edges = {}
    for here, f in mods.items():
        text = re.sub(r"//[^\n]*", "", f.read_text())
        edges[here] = {t for t in references(text, here, mods) if t != here and not related(t, here)}
    comps = [c for c in sccs(mods, edges) if len(c) > 1]
    return mods, edges, comps


def name(m):
    return "::".join(m) or "(root)"


def main():
    roots = [Path(a) for a in sys.argv[1:]] or sorted(
        p.parent.parent for p in Path("crates").glob("*/src/lib.rs")
    )
    bad = 0
    for crate in roots:
        mods, edges, comps = crate_cycles(crate)
        n_edges = sum(len(e) for e in edges.values())
        print(f"{crate.name}: {len(mods)} modules, {n_edges} edges, {len(comps)} cycle(s)")
        for comp in comps:
            bad += 1
            print("  cycle: " + ", ".join(name(m) for m in comp))
            for a in comp:
                for b in sorted(edges[a] & set(comp)):
                    print(f"    {name(a)} -> {name(b)}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
