#!/usr/bin/env python3
"""Check ARCHITECTURE.md's import promises on the workspace's Rust sources (stdlib only).

1. "No two files import each other": build a file-level dependency graph per crate and
   report every strongly connected component of more than one file as a cycle.
2. "No module reaches back up": under each module P, group files by the child of P they
   live in (child folder or child file); the edges between those sibling groups must be
   acyclic as well.

An edge F -> G exists when F names something through a path that resolves into G's
module: `use` trees (groups, `self`, `as`, globs) and inline paths starting with `crate::`,
`$crate::`, `super::`, `self::`, a child module of the current module, or a name that a
`use` bound to a module (`use crate::scene::camera;` ... `camera::Camera`). A path resolves
to its longest prefix that is a known module; the item lives in that module's file (so a
re-export in a mod.rs counts as that mod.rs). Comments, doc comments and string/char
literals are skipped by the tokenizer; `mod x;` declarations are not edges.

Usage: check_imports.py [--graph] [--root DIR]      exit status 1 when violations exist.
"""
import argparse
import bisect
import re
import sys
from collections import defaultdict, deque
from pathlib import Path

CRATES = {"core/src": "voltf_core", "app/render/src": "voltf_render",
          "app/src": "voltf", "tests/src": "voltf_tests"}


def _block_comment(depth):
    """A regex for a /* */ comment with up to `depth` levels of nesting (Rust nests them)."""
    inner = _block_comment(depth - 1) if depth else None
    return r"/\*(?:[^*/]|\*(?!/)|/(?!\*)" + (f"|{inner}" if inner else "") + r")*\*/"


# What the scanner blanks out: comments (doc comments too), string and char literals. A
# lifetime is matched (and kept) only so that `'a` is not read as the start of a char.
SKIP = re.compile(r"""(?=[/"'bcr])(?:     # (the look-ahead only makes it fast)
   //[^\n]*
 | """ + _block_comment(4) + r"""
 | (?<!\w)[bc]?r(?P<hashes>\#*)".*?"(?P=hashes)
 | (?:(?<!\w)[bc])?"(?:\\.|[^"\\])*"
 | (?:(?<!\w)b)?'(?:\\(?:u\{[0-9a-fA-F_]*\}|x[0-9a-fA-F]{2}|.)|[^\\'\n])'
 | (?P<life>'[A-Za-z_]\w*))
""", re.S | re.X)
# MOD and USE start with their keyword (a literal prefix: fast); see `keyword` below.
MOD = re.compile(r"mod\s+(?:r#)?(\w+)\s*([;{])")            # `mod x;` / inline `mod x {`
USE = re.compile(r"use\b([^;]*);")                           # a whole use declaration
USE_TOKEN = re.compile(r"(?:r#)?\w+|::|[{}*,]")             # `$crate` reads as `crate`
PUB_IN = re.compile(r"\bpub\s*\(\s*in\b[^)]*\)")            # a visibility, not an import
# An inline path of two or more segments that does not continue a longer path or a field
# (possessive and atomic so that the scan stays fast).
PATH = re.compile(r"(?<![:.$])(\$?\b[A-Za-z_]\w*+(?>\s*::\s*[A-Za-z_]\w*+)+)")


def keyword(regex, code):
    """regex.finditer for a regex starting with a keyword, skipping hits inside a word."""
    pos = 0
    while m := regex.search(code, pos):
        if m.start() and (code[m.start() - 1].isalnum() or code[m.start() - 1] in "_$#"):
            pos = m.start() + 1
            continue
        pos = m.end()
        yield m


def blank(m):
    """Replace a comment or literal by spaces, keeping its newlines (and so line numbers)."""
    text = m.group()
    if m.group("life"):
        return text
    return " " * len(text) if "\n" not in text else re.sub(r"[^\n]", " ", text)


class FileInfo:
    """What one file declares and names. A scope is the chain of inline modules (a tuple)
    an offset sits in: `super` inside `mod tests { }` is the file's own module."""

    def __init__(self, path, text):
        self.path, self.uses, self.paths = path, [], []
        self.text = code = SKIP.sub(blank, text)
        if re.search(r"#\s*!?\s*\[\s*path\s*=", code):  # none today; warn should one appear
            print(f"warning: {path}: #[path] attribute is not supported", file=sys.stderr)
        # Inline modules: the span from `mod x {` to its matching `}`.
        braces = [(m.start(), m.group()) for m in re.finditer(r"[{}]", code)]
        self.inline, self.mods = [], []  # inline: (start, end, scope); mods: (scope, name, inline)
        for m in keyword(MOD, code):
            scope = self.scope_at(m.start())
            self.mods.append((scope, m.group(1), m.group(2) == "{"))
            if m.group(2) == "{":
                depth, end = 0, len(code)
                for pos, ch in braces[bisect.bisect_left(braces, (m.end() - 1, "")):]:
                    depth += 1 if ch == "{" else -1
                    if depth == 0:
                        end = pos
                        break
                self.inline.append((m.end() - 1, end, scope + (m.group(1),)))
        spans = []  # use declarations are parsed as trees, then hidden from the path scan
        for m in keyword(USE, code):
            toks = [(t.group(), m.start(1) + t.start()) for t in USE_TOKEN.finditer(m.group(1))]
            toks += [(";", m.end())] * 3
            self._use_tree(toks, 0, self.scope_at(m.start()), [])
            spans.append(m.span())
        spans += [m.span() for m in PUB_IN.finditer(code)]
        pieces, last = [], 0
        for a, b in sorted(spans):
            pieces += [code[last:a], " " * (b - a)]
            last = b
        code = "".join(pieces) + code[last:]
        for m in PATH.finditer(code):
            segs = [s.strip() for s in m.group(1).split("::")]
            self.paths.append((self.scope_at(m.start()), segs, m.start()))

    def scope_at(self, offset):
        """The innermost inline module holding offset (spans nest, so the last one wins)."""
        return ([()] + [sc for start, end, sc in self.inline if start < offset < end])[-1]

    def line(self, offset):
        return self.text.count("\n", 0, offset) + 1

    def _use_tree(self, toks, i, scope, prefix):
        """Parse the use tree at toks[i] (toks end with ';' sentinels); record each leaf as
        (scope, path, alias, offset, glob); return the index after the tree."""
        segs = []
        while True:
            val, off = toks[i]
            if val == "::":
                i += 1
            elif val == "{":  # a group: each member extends prefix + segs
                i += 1
                while toks[i][0] not in ("}", ";"):
                    i = self._use_tree(toks, i, scope, prefix + segs)
                    i += toks[i][0] == ","
                return i + 1
            elif val == "*":
                self.uses.append((scope, prefix + segs, None, off, True))
                return i + 1
            elif val in ("}", ",", ";"):
                return i
            else:
                segs.append(val.removeprefix("r#"))
                i += 1
                if toks[i][0] != "::":  # a leaf: `a::b`, `a::b as c`, `a::{self}`
                    full, alias = prefix + segs, segs[-1]
                    if full[-1] == "self" and len(full) > 1:
                        full, alias = full[:-1], full[-2]
                    if toks[i][0] == "as":
                        alias, i = toks[i + 1][0], i + 2
                    self.uses.append((scope, full, alias, off, False))
                    return i


def build(root):
    """Walk each crate's module tree from its roots; resolve every path to an edge."""
    files, modfile, fmods, orphans = {}, {}, {}, []
    for rel in CRATES:
        src = root / rel
        if not src.is_dir():
            continue
        roots = [src / "lib.rs", src / "main.rs", *sorted((src / "bin").glob("*.rs")),
                 *sorted((src / "bin").glob("*/main.rs"))]
        for rootfile in (r for r in roots if r.is_file()):
            key = rootfile.relative_to(root).as_posix()
            queue = deque([(rootfile, (), rootfile.parent)])  # (file, module path, child dir)
            while queue:
                path, mod, cdir = queue.popleft()
                rp = path.relative_to(root).as_posix()
                if rp not in files:
                    files[rp] = FileInfo(rp, path.read_text(encoding="utf-8", errors="replace"))
                fmods.setdefault(rp, (key, mod))
                modfile[(key, mod)] = rp
                for scope, name, inline in files[rp].mods:
                    child = mod + scope + (name,)
                    if inline:
                        modfile[(key, child)] = rp
                        continue
                    d = cdir.joinpath(*scope)
                    for cand in (d / f"{name}.rs", d / name / "mod.rs"):
                        if cand.is_file():
                            queue.append((cand, child, d / name))
                            break
                    else:
                        print(f"warning: {rp}: no file for `mod {name};`", file=sys.stderr)
        for f in sorted(src.rglob("*.rs")):
            if f.relative_to(root).as_posix() not in files:
                orphans.append(f.relative_to(root).as_posix())
    # `#[macro_export] macro_rules! name` lives at the crate root by path, but in its file.
    macros = {}
    for rp, info in files.items():
        for name in re.findall(r"#\[macro_export\]\s*macro_rules!\s*(\w+)", info.text):
            macros[(fmods[rp][0], name)] = rp
    children = defaultdict(set)
    for key, mod in modfile:
        if mod:
            children[(key, mod[:-1])].add(mod[-1])

    edges = {}  # (F, G) -> (line, path text) of the first occurrence
    for rp, info in files.items():
        key, mod = fmods[rp]
        aliases = defaultdict(dict)  # scope -> {name: module path} bound by `use`

        def absolute(scope, segs):
            """The path from the crate root that segs names in scope, or None if external."""
            here, first = mod + scope, segs[0]
            if first in ("crate", "$crate"):
                base, rest = (), segs[1:]
            elif first in ("self", "super"):
                base, rest = here, list(segs)
                while rest and rest[0] in ("self", "super"):
                    if rest.pop(0) == "super":
                        if not base:
                            return None
                        base = base[:-1]
            else:  # 2018 relative path: a child module or a `use`-bound module name,
                s = scope  # looked up outward too (test modules `use super::*`)
                while True:
                    if first in children[(key, mod + s)]:
                        base = mod + s + (first,)
                        break
                    if first in aliases[s]:
                        base = aliases[s][first]
                        break
                    if not s:
                        return None
                    s = s[:-1]
                rest = segs[1:]
            return base + tuple(rest)

        def resolve(scope, segs):
            """The longest prefix of the absolute path that is a module: the item's home."""
            full = absolute(scope, segs)  # None for external crates and local items
            return None if full is None else next(
                full[:k] for k in range(len(full), -1, -1) if (key, full[:k]) in modfile)

        for _ in range(2):  # two passes so that `use` lines may build on each other
            for scope, segs, alias, _off, glob in info.uses:
                full = absolute(scope, segs)
                if full is not None and not glob and alias != "_" and (key, full) in modfile:
                    aliases[scope][alias] = full  # `use crate::scene::camera;` binds `camera`
        found = [(s, g, o, "::".join(g) + ("::*" if glob else "")) for s, g, _a, o, glob in info.uses]
        found += [(s, g, o, "::".join(g)) for s, g, o in info.paths]
        for scope, segs, off, text in sorted(found, key=lambda f: f[2]):
            full = absolute(scope, segs) if segs else None
            if full is not None and len(full) == 1 and (key, full[0]) in macros:
                home = macros[(key, full[0])]
            else:
                target = resolve(scope, segs) if segs else None
                home = None if target is None else modfile[(key, target)]
            if home is None or home == rp:
                continue
            edge = (rp, home)
            if edge not in edges:  # the first occurrence is the witness
                edges[edge] = (info.line(off), text)
    return files, fmods, modfile, edges, orphans


def sccs(nodes, succ):
    """Strongly connected components of more than one node, by plain reachability (a few
    hundred nodes: a search from each one is cheap)."""
    reach = {}
    for v in nodes:
        seen, todo = {v}, [v]
        while todo:
            for w in succ[todo.pop()] - seen:
                seen.add(w)
                todo.append(w)
        reach[v] = seen
    comps = {frozenset(w for w in reach[v] if v in reach.get(w, ())) for v in nodes}
    return [set(c) for c in comps if len(c) > 1]


def closed_walk(comp, succ):
    """A walk inside comp from its first node through every node and back (BFS hops)."""
    start = min(comp)
    walk, todo = [start], set(comp) - {start}

    def hop(src, goal):  # shortest path src -> some node in goal, within comp
        prev, q = {src: None}, deque([src])
        while q:
            v = q.popleft()
            for w in sorted(succ[v] & comp):
                if w not in prev:
                    prev[w] = v
                    if w in goal:
                        path = [w]
                        while prev[path[-1]] != src:
                            path.append(prev[path[-1]])
                        return path[::-1]
                    q.append(w)
        return []
    while todo:
        step = hop(walk[-1], todo)
        walk += step
        todo -= set(step)
    return walk + hop(walk[-1], {start})


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--graph", action="store_true", help="print every file edge")
    ap.add_argument("--root", type=Path, default=Path(__file__).resolve().parent.parent)
    args = ap.parse_args()
    files, fmods, modfile, edges, orphans = build(args.root.resolve())
    for o in orphans:
        print(f"note: {o} is not reached from any crate root", file=sys.stderr)
    succ = defaultdict(set)
    for a, b in edges:
        succ[a].add(b)
    if args.graph:
        for (a, b), (line, text) in sorted(edges.items()):
            print(f"edge: {a} -> {b} ({a}:{line} {text})")
    violations = []

    # 1. file cycles
    for comp in sorted(sccs(files, succ), key=min):
        walk = closed_walk(comp, succ)
        wits = "; ".join(f"{a}:{edges[(a, b)][0]} {edges[(a, b)][1]}" for a, b in zip(walk, walk[1:]))
        violations.append(f"cycle: {' -> '.join(walk)} ({wits})")

    # 2. sibling groups under each common parent module (ancestor imports are skipped here)
    gsucc, gwit = defaultdict(set), {}
    for (a, b), (line, text) in sorted(edges.items()):
        (ka, ma), (kb, mb) = fmods[a], fmods[b]
        k = 0
        while k < min(len(ma), len(mb)) and ma[k] == mb[k]:
            k += 1
        if ka != kb or k == len(ma) or k == len(mb):
            continue
        ga, gb = (ka, ma[:k + 1]), (kb, mb[:k + 1])
        gsucc[ga].add(gb)
        gwit.setdefault((ga, gb), f"{a}:{line} {text}")

    def label(g):  # `name/` for a child folder, `name.rs` for a child file
        f = modfile[g]
        return g[1][-1] + ("/" if f.endswith("/mod.rs") or any(
            k == g[0] and m[:len(g[1])] == g[1] and modfile[(k, m)] != f for k, m in modfile)
            else ".rs")
    for comp in sorted(sccs(list(gsucc), gsucc), key=min):
        if all(label(g).endswith(".rs") for g in comp):
            continue  # only single-file siblings: the very same cycle is reported above
        walk = closed_walk(comp, gsucc)
        parent = modfile[(walk[0][0], walk[0][1][:-1])]
        wits = "; ".join(gwit[(a, b)] for a, b in zip(walk, walk[1:]))
        violations.append(f"folder cycle under {parent}: "
                          f"{' -> '.join(label(g) for g in walk)} ({wits})")

    for v in violations:
        print(v)
    print(f"check_imports: {len(files)} files, {len(edges)} edges, {len(violations)} violations")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
