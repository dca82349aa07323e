#!/usr/bin/env python3
"""The workspace's structure, checked from its sources: the file-level import graph of every
crate (an import cycle between files is an error), the size of the core's files, and the core's
normal dependencies (no DDS, MCAP, plotting or async crate).

    python3 tests/structure.py          # prints the problems, exit status 1 if there are any

A file imports another when it names a path into it: `use crate::a::b::X`, `super::x::Y`,
`self::x`, a child module `x::Y`, or such a path inline in the code. Paths through a
re-export (`pub use x::Y` in a mod.rs or lib.rs) are followed to the file that defines the
name, so that `crate::Params` is an import of config.rs, not of lib.rs. Declaring a module
(`mod x;`) is not an import. `#[cfg(test)]` modules are left out: a test may use anything.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CRATES = {
    "pta_walker": ROOT / "src",
    "pta_core": ROOT / "crates/pta_core/src",
    "ros_args": ROOT / "crates/ros_args/src",
    "rosbag2_mcap": ROOT / "crates/rosbag2_mcap/src",
}
CORE_MAX_LINES = 600
# Crates the core must not depend on (as normal dependencies, at any depth).
CORE_FORBIDDEN = re.compile(
    r"^(rustdds|ros2-client|mcap|plotters|tokio|smol|async-\w+|futures\w*|mio|serde_yaml\w*)$"
)

PATH_RE = re.compile(r"\b(crate|super|self)((?:::[A-Za-z_][A-Za-z0-9_]*)+)")
USE_RE = re.compile(r"^\s*(pub(?:\([^)]*\))?\s+)?use\s+([^;]+);", re.M | re.S)
MOD_RE = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+([a-z_][a-z0-9_]*)\s*;", re.M)


def strip(text: str) -> str:
    """The code without comments, string literals and #[cfg(test)] modules."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r'"(?:\\.|[^"\\])*"', '""', text)
    out, i = [], 0
    for m in re.finditer(r"#\[cfg\(test\)\]\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+\w+\s*\{", text):
        if m.start() < i:
            continue
        out.append(text[i:m.start()])
        depth, j = 1, m.end()
        while j < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[j], 0)
            j += 1
        i = j
    out.append(text[i:])
    text = "".join(out)
    # inside an inline `mod x { ... }`, `super::` is the file itself
    out, i = [], 0
    for m in re.finditer(r"(?:pub(?:\([^)]*\))?\s+)?mod\s+\w+\s*\{", text):
        if m.start() < i:
            continue
        depth, j = 1, m.end()
        while j < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[j], 0)
            j += 1
        out.append(text[i:m.end()])
        out.append(text[m.end():j].replace("super::", "self::"))
        i = j
    out.append(text[i:])
    return "".join(out)


def expand_use(tree: str) -> list[str]:
    """`a::{b, c::{d, e}}` -> ["a::b", "a::c::d", "a::c::e"]."""
    tree = re.sub(r"\s+", "", tree)
    if "{" not in tree:
        return [tree.split(" as ")[0]]
    head, _, rest = tree.partition("{")
    inner = rest[:-1]
    parts, depth, cur = [], 0, ""
    for ch in inner:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += {"{": 1, "}": -1}.get(ch, 0)
        cur += ch
    if cur:
        parts.append(cur)
    out = []
    for p in parts:
        for e in expand_use(p):
            out.append(head + e if e != "self" else head.rstrip(":"))
    return out


class Crate:
    def __init__(self, name: str, src: Path):
        self.name, self.src = name, src
        self.files: dict[tuple[str, ...], Path] = {}  # module path -> file
        self.code: dict[tuple[str, ...], str] = {}
        self.reexports: dict[tuple[str, ...], dict[str, list[str]]] = {}
        self.children: dict[tuple[str, ...], set[str]] = {}
        for f in sorted(src.rglob("*.rs")):
            rel = f.relative_to(src).with_suffix("")
            parts = tuple(rel.parts)
            if parts[-1] in ("mod", "lib", "main"):
                parts = parts[:-1]
            if f.name == "main.rs" and name == "pta_walker":
                parts = ("<bin>",)
            self.files[parts] = f
        for mod, f in self.files.items():
            code = strip(f.read_text())
            self.code[mod] = code
            self.children[mod] = set(MOD_RE.findall(code))
            rex: dict[str, list[str]] = {}
            for m in USE_RE.finditer(code):
                if not m.group(1):
                    continue
                for p in expand_use(m.group(2)):
                    segs = p.split("::")
                    rex[segs[-1]] = segs
            self.reexports[mod] = rex

    def absolute(self, mod: tuple[str, ...], segs: list[str]) -> list[str] | None:
        """A path as segments from the crate root, or None if it leaves the crate."""
        base = mod if mod != ("<bin>",) else ()
        head = segs[0]
        if head == "crate":
            return segs[1:]
        if head == "self":
            return list(base) + segs[1:]
        if head == "super":
            up = list(base)
            while segs and segs[0] == "super":
                up = up[:-1]
                segs = segs[1:]
            return up + segs
        if head in self.children.get(mod, ()):
            return list(base) + segs
        return None

    def resolve(self, segs: list[str], depth: int = 0) -> tuple[str, ...] | None:
        """The file module that defines what the absolute path `segs` names."""
        mod: tuple[str, ...] = ()
        i = 0
        while i < len(segs) and mod + (segs[i],) in self.files:
            mod += (segs[i],)
            i += 1
        if i < len(segs) and depth < 8:
            target = self.reexports.get(mod, {}).get(segs[i])
            if target is not None:
                t = self.absolute(mod, target)
                if t is not None:
                    r = self.resolve(t + segs[i + 1:], depth + 1)
                    if r is not None:
                        return r
        return mod

    def imports(self) -> dict[tuple[str, ...], set[tuple[str, ...]]]:
        graph: dict[tuple[str, ...], set[tuple[str, ...]]] = {}
        for mod, code in self.code.items():
            deps: set[tuple[str, ...]] = set()
            paths = [m.group(1) + m.group(2) for m in PATH_RE.finditer(code)]
            for m in USE_RE.finditer(code):
                paths.extend(expand_use(m.group(2)))
            for p in paths:
                segs = [s for s in p.split("::") if s]
                if not segs or segs[0] == "*":
                    continue
                a = self.absolute(mod, segs)
                if a is None:
                    continue
                target = self.resolve(a)
                # a file's own mod declarations and re-exports make it no importer of its
                # children's importers: only real paths count; a module never imports itself
                if target is not None and target != mod:
                    deps.add(target)
            graph[mod] = deps
        return graph


def cycles(graph: dict[tuple[str, ...], set[tuple[str, ...]]]) -> list[list[tuple[str, ...]]]:
    """Strongly connected components with more than one file (Tarjan)."""
    index: dict = {}
    low: dict = {}
    stack: list = []
    on: set = set()
    out: list = []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in graph:
                continue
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
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in graph:
        if v not in index:
            visit(v)
    return out


def name(c: Crate, mod: tuple[str, ...]) -> str:
    return str(c.files[mod].relative_to(ROOT))


def problems() -> list[str]:
    found = []
    for cname, src in CRATES.items():
        c = Crate(cname, src)
        g = c.imports()
        for comp in cycles(g):
            edges = [
                f"{name(c, a)} -> {name(c, b)}" for a in comp for b in sorted(g[a]) if b in comp
            ]
            found.append(f"{cname}: import cycle between {len(comp)} files: " + "; ".join(edges))
    for f in sorted(CRATES["pta_core"].rglob("*.rs")):
        n = len(f.read_text().splitlines())
        if n > CORE_MAX_LINES:
            found.append(f"{f.relative_to(ROOT)}: {n} lines (at most {CORE_MAX_LINES} in pta_core)")
    tree = subprocess.run(
        ["cargo", "tree", "-p", "pta_core", "-e", "normal", "--prefix", "none", "--offline"],
        cwd=ROOT, capture_output=True, text=True,
    )
    if tree.returncode != 0:
        found.append(f"cargo tree -p pta_core failed: {tree.stderr.strip()}")
    else:
        for line in tree.stdout.splitlines():
            crate = line.split(" ")[0]
            if CORE_FORBIDDEN.match(crate):
                found.append(f"pta_core depends on {crate} ({line.strip()})")
    return found


def main() -> int:
    p = problems()
    for line in p:
        print(line)
    print(f"{len(p)} structure problems")
    return 1 if p else 0


if __name__ == "__main__":
    sys.exit(main())
