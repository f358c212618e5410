#!/usr/bin/env python3
"""Import circles between the files of a crate's src/: the cycles of modules that use each
other (`crate::…` and `super::…` paths in code, outside comments and `#[cfg(test)]`), up to
six modules long. A cycle is a place to look, not a verdict.

    python3 tools/module-cycles.py plugin/src scenario/src headless/src
"""
import re
import sys
from pathlib import Path


def modules(src: Path) -> dict:
    out = {}
    for f in src.rglob("*.rs"):
        rel = f.relative_to(src).with_suffix("")
        parts = [p for p in rel.parts if p not in ("mod", "lib", "main")]
        out["::".join(parts)] = f
    return out


def edges(src: Path) -> dict:
    mods = modules(src)
    graph = {}
    for m, f in mods.items():
        code = f.read_text().split("#[cfg(test)]")[0]
        # code only: a doc comment's link is no import
        text = "\n".join(l for l in code.splitlines() if not l.lstrip().startswith("//"))
        here = m.split("::") if m else []
        parent = here if f.name == "mod.rs" else here[:-1]
        deps = set()
        for path in re.findall(r"\b(crate|super)::([a-z_][a-z0-9_:]*)", text):
            parts = (parent if path[0] == "super" else []) + path[1].split("::")
            for k in range(len(parts), 0, -1):
                cand = "::".join(parts[:k])
                if cand in mods and cand != m:
                    # a parent module declaring its children is not an import
                    if not cand.startswith(m + "::") or m == "":
                        deps.add(cand)
                    break
        graph[m] = deps
    return graph


def cycles(graph: dict) -> list:
    found, seen = [], set()

    def walk(node, stack):
        for nxt in sorted(graph.get(node, ())):
            if nxt in stack:
                cyc = stack[stack.index(nxt):]
                key = frozenset(cyc)
                if key not in seen:
                    seen.add(key)
                    found.append(cyc + [nxt])
            elif len(stack) < 6:
                walk(nxt, stack + [nxt])

    for n in sorted(graph):
        walk(n, [n])
    return found


if __name__ == "__main__":
    total = 0
    for src in sys.argv[1:]:
        for c in cycles(edges(Path(src))):
            total += 1
            print(f"{src}: {' -> '.join(c)}")
    print(f"{total} cycles")
