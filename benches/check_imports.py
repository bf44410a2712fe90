#!/usr/bin/env python3
"""The import graph of src/ (docs/architecture.md, "Invariants" 1): one node
per file module, an edge for every `use` or path that names another module
(`crate::...`, `super::...`, `super::*`, a child by name), test modules
(`#[cfg(test)] mod tests` and `tests.rs` files) reported apart. Prints every
circle and every import that runs up the layers, and exits 1 if a non-test
module has either.

Usage: python3 benches/check_imports.py [SRC_DIR]   (default: src)
"""
import collections
import os
import re
import sys

LAYERS = ["numeric", "model", "solvers", "backend", "report", "study", "page", "cli"]

root = sys.argv[1] if len(sys.argv) > 1 else "src"
files = {}
for d, _, fs in os.walk(root):
    for f in fs:
        if f.endswith(".rs"):
            p = os.path.join(d, f)
            parts = os.path.relpath(p, root)[:-3].split(os.sep)
            if parts[-1] == "mod":
                parts = parts[:-1]
            if parts in (["lib"], ["main"]):
                continue
            files["::".join(parts)] = p
mods = set(files)


def resolve(path):
    segs = [s for s in path.split("::") if s]
    for i in range(len(segs), 0, -1):
        m = "::".join(segs[:i])
        if m in mods:
            return m
    return None


edges = collections.defaultdict(set)
test_edges = collections.defaultdict(set)
for m, p in files.items():
    text = re.sub(r"//[^\n]*", "", open(p).read())
    cut = text.find("#[cfg(test)]\nmod tests")
    parts = [(text, False)] if cut < 0 else [(text[:cut], False), (text[cut:], True)]
    if m.endswith("::tests"):
        parts = [(text, True)]
    parent = m.split("::")[:-1]
    for src, is_test in parts:
        out = test_edges if is_test else edges
        # in a test module, `super` is the module under test itself
        sup = m.split("::") if (is_test and not m.endswith("::tests")) else parent

        def add(t):
            if t and t != m:
                out[m].add(t)

        for mm in re.finditer(r"crate::((?:\w+::)*)\{([^;]*?)\}", src):
            for item in re.findall(r"\w+(?:::\w+)*", mm.group(2)):
                add(resolve(mm.group(1) + item))
        for mm in re.finditer(r"crate::(\w+(?:::\w+)*)", src):
            add(resolve(mm.group(1)))
        for mm in re.finditer(r"super::((?:\w+::)*)\{([^;]*?)\}", src):
            for item in re.findall(r"\w+(?:::\w+)*", mm.group(2)):
                add(resolve("::".join(sup) + "::" + mm.group(1) + item))
        for mm in re.finditer(r"super::(\w+(?:::\w+)*|\*)", src):
            g = mm.group(1)
            target = "::".join(sup) if g == "*" else resolve("::".join(sup) + "::" + g)
            add(target or "::".join(sup))
        for c in mods:
            if c.startswith(m + "::") and c.count("::") == m.count("::") + 1:
                name = c.split("::")[-1]
                if re.search(r"(?<![\w:])" + name + r"::", src) or re.search(
                    r"\buse " + name + r"\b", src
                ):
                    add(c)

# circles (Tarjan) among the non-test edges
index, low, stack, on, sccs, n = {}, {}, [], set(), [], [0]
sys.setrecursionlimit(10000)


def visit(v):
    index[v] = low[v] = n[0]
    n[0] += 1
    stack.append(v)
    on.add(v)
    for w in edges.get(v, ()):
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
        sccs.append(comp)


for v in sorted(mods):
    if v not in index:
        visit(v)
bad = 0
for comp in sccs:
    if len(comp) > 1:
        bad += 1
        print("circle:", " <-> ".join(sorted(comp)))


def up(a, b):
    la, lb = a.split("::")[0], b.split("::")[0]
    return la in LAYERS and lb in LAYERS and LAYERS.index(lb) > LAYERS.index(la)


for graph, what in ((edges, ""), (test_edges, " (test module)")):
    for a in sorted(graph):
        for b in sorted(graph[a]):
            if up(a, b):
                print(f"up: {a} -> {b}{what}")
                bad += what == ""
count = sum(len(v) for v in edges.values())
print(f"{len(mods)} modules, {count} imports, {bad} problems")
sys.exit(1 if bad else 0)
