"""Which modules of a Rust crate refer to each other in a loop.

    python tools/module_cycles.py [crates/trunk-kinematics/src]

Every path a module's source names (`crate::a::b::X`, `super::X`, `self::x::Y`, a child
module's `x::Y`, in `use` lines or in code; comments and strings left out) is an edge from that
module to the module that defines the item, following `use` re-exports to the definition. A
call of a method of a type whose `impl` blocks sit in several modules (`self.f(` inside them,
`Robot::f(` or `robot.f(` anywhere) is an edge to the module that defines `f`. Test code
(`#[cfg(test)]` items and modules) is left out. Prints every strongly connected set of modules
(a loop of references) with its edges, and exits with status 1 if there is one, 0 if the
modules form layers.
"""

from __future__ import annotations

import os
import re
import sys

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


def strip(src: str) -> str:
    """The source without comments, string and char literals."""
    src = re.sub(r"/\*.*?\*/", " ", src, flags=re.S)
    src = re.sub(r"//[^\n]*", " ", src)
    src = re.sub(r'r#*"(?:.|\n)*?"#*', '""', src)
    src = re.sub(r'"(?:\\.|[^"\\])*"', '""', src)
    return re.sub(r"'(?:\\.|[^'\\\n])'", "' '", src)


def without_tests(src: str) -> str:
    """The source without its `#[cfg(test)]` items (inline test modules, test helpers)."""
    out, i = [], 0
    for m in re.finditer(r"#\[cfg\(test\)\]", src):
        if m.start() < i:
            continue
        out.append(src[i : m.start()])
        j = m.end()
        # The item runs to its `;` or to the brace that closes its first `{`.
        depth = 0
        while j < len(src):
            if src[j] == ";" and depth == 0:
                j += 1
                break
            if src[j] == "{":
                depth += 1
            elif src[j] == "}":
                depth -= 1
                if depth == 0:
                    j += 1
                    break
            j += 1
        i = j
    out.append(src[i:])
    return "".join(out)


def impl_blocks(src: str) -> list[tuple[str, str]]:
    """The type and body of every inherent `impl` block of a source (`impl<..> Type<..> {`)."""
    out = []
    for m in re.finditer(rf"\bimpl\b\s*(?:<[^{{;]*?>)?\s*({IDENT})\s*(?:<[^{{;]*?>)?\s*\{{", src):
        depth, j = 1, m.end()
        while j < len(src) and depth:
            depth += (src[j] == "{") - (src[j] == "}")
            j += 1
        out.append((m.group(1), src[m.end() : j]))
    return out


def split_group(group: str) -> list[str]:
    parts, depth, cur = [], 0, ""
    for ch in group:
        depth += ch == "{"
        depth -= ch == "}"
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    parts.append(cur)
    return [p.strip() for p in parts if p.strip()]


def expand(text: str) -> list[tuple[list[str], str]]:
    """`a::b::{c, d::e as f}` -> ([a, b, c], c), ([a, b, d, e], f)."""
    path = rf"((?:{IDENT}\s*::\s*)*)(\{{.*\}}|{IDENT}|\*)(?:\s+as\s+({IDENT}))?\s*$"
    m = re.match(path, text, re.S)
    if not m:
        return []
    prefix = [s for s in re.split(r"\s*::\s*", m.group(1).strip()) if s]
    tail = m.group(2)
    if tail.startswith("{"):
        out = []
        for part in split_group(tail[1:-1]):
            if part == "self":
                out.append((prefix, prefix[-1] if prefix else "self"))
            else:
                out += [(prefix + segs, alias) for segs, alias in expand(part)]
        return out
    return [(prefix + [tail], m.group(3) or tail)]


class Crate:
    def __init__(self, root: str) -> None:
        self.src: dict[tuple[str, ...], str] = {}
        for d, _, fs in os.walk(root):
            for f in sorted(fs):
                if f.endswith(".rs"):
                    rel = os.path.relpath(os.path.join(d, f), root)[:-3].split(os.sep)
                    if rel[-1] in ("mod", "lib"):
                        rel = rel[:-1]
                    with open(os.path.join(d, f), encoding="utf-8") as fh:
                        self.src[tuple(rel)] = without_tests(strip(fh.read()))
        # Test-only modules (declared `#[cfg(test)] mod x;`) are not part of the library.
        for mod in list(self.src):
            parent = self.src.get(mod[:-1], "") if mod else ""
            if mod and not re.search(rf"\bmod\s+{mod[-1]}\s*;", parent):
                del self.src[mod]
        # Per module: name -> absolute path it imports (`use`), for re-export resolution.
        self.uses: dict[tuple[str, ...], dict[str, list[str]]] = {}
        for mod, src in self.src.items():
            names: dict[str, list[str]] = {}
            for m in re.finditer(r"\buse\s+([^;]*);", src):
                for segs, alias in expand(m.group(1)):
                    absolute = self.absolute(mod, segs)
                    if absolute is not None and segs[-1] != "*":
                        names[alias] = absolute
            self.uses[mod] = names

    def children(self, mod: tuple[str, ...]) -> set[str]:
        return {m[len(mod)] for m in self.src if len(m) == len(mod) + 1 and m[: len(mod)] == mod}

    def absolute(self, mod: tuple[str, ...], segs: list[str]) -> list[str] | None:
        """A path named in `mod` as a path from the crate root (None: another crate's)."""
        if not segs:
            return None
        head, rest = segs[0], segs[1:]
        if head == "crate":
            return rest
        if head == "self":
            return list(mod) + rest
        if head == "super":
            base = list(mod)
            while segs and segs[0] == "super":
                base = base[:-1]
                segs = segs[1:]
            return base + segs
        if head in self.children(mod):
            return list(mod) + segs
        return None

    def defining(self, path: list[str], depth: int = 0) -> tuple[str, ...] | None:
        """The module that defines the item at `path` (re-exports followed)."""
        k = max((k for k in range(len(path) + 1) if tuple(path[:k]) in self.src), default=0)
        mod = tuple(path[:k])
        rest = path[k:]
        if rest and depth < 20:
            target = self.uses.get(mod, {}).get(rest[0])
            if target is not None and target != path:
                return self.defining(target + rest[1:], depth + 1)
        return mod

    def methods(self) -> dict[str, dict[str, set[tuple[str, ...]]]]:
        """Per type with `impl` blocks in more than one module: its methods' names and the
        modules that define them."""
        where: dict[str, dict[str, set[tuple[str, ...]]]] = {}
        for mod, src in self.src.items():
            for ty, block in impl_blocks(src):
                for m in re.finditer(rf"\bfn\s+({IDENT})", block):
                    where.setdefault(ty, {}).setdefault(m.group(1), set()).add(mod)
        return {ty: names for ty, names in where.items() if len(set().union(*names.values())) > 1}

    def calls(self, mod: tuple[str, ...], methods: dict[str, dict[str, set[tuple[str, ...]]]]):
        """The modules whose methods `mod` calls on a type with `impl` blocks in several
        modules: `self.f(` and `Self::f(` inside that type's `impl` blocks; `ty::f(`, and
        `x.f(` for a variable named after the type (`robot.f(` for `Robot`), anywhere."""
        src = self.src[mod]
        call = rf"\s*({IDENT})\s*(?:::\s*<[^;{{}}]*?>\s*)?\("
        found: set[tuple[str, ...]] = set()
        for ty, names in methods.items():
            texts = [block for t, block in impl_blocks(src) if t == ty]
            receivers = [r"\bself\s*\.", r"\bSelf\s*::"]
            for text in texts:
                for r in receivers:
                    for m in re.finditer(r + call, text):
                        found |= names.get(m.group(1), set())
            variable = re.sub(r"(?<!^)([A-Z])", r"_\1", ty).lower()
            for r in [rf"\b{ty}\s*::", rf"\b{variable}\s*\."]:
                for m in re.finditer(r + call, src):
                    found |= names.get(m.group(1), set())
        found.discard(mod)
        return found

    def edges(self) -> dict[tuple[str, ...], set[tuple[str, ...]]]:
        out: dict[tuple[str, ...], set[tuple[str, ...]]] = {}
        methods = self.methods()
        for mod, src in self.src.items():
            refs = self.calls(mod, methods)
            starts = ["crate", "super", "self", *sorted(self.children(mod))]
            heads = "|".join(starts)
            tail = rf"(?:\{{[^;]*?\}}|{IDENT}|\*)"
            pattern = rf"(?<![A-Za-z0-9_:])((?:{heads})\s*::(?:\s*{IDENT}\s*::)*\s*{tail})"
            for m in re.finditer(pattern, src):
                for segs, _ in expand(m.group(1)):
                    absolute = self.absolute(mod, [s for s in segs if s != "*"])
                    if absolute is not None:
                        target = self.defining(absolute)
                        if target is not None and target != mod:
                            refs.add(target)
            out[mod] = refs
        return out


def loops(edges: dict[tuple[str, ...], set[tuple[str, ...]]]) -> list[list[tuple[str, ...]]]:
    index: dict[tuple[str, ...], int] = {}
    low: dict[tuple[str, ...], int] = {}
    stack: list[tuple[str, ...]] = []
    found: list[list[tuple[str, ...]]] = []

    def visit(v: tuple[str, ...]) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    sys.setrecursionlimit(10_000)
    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def name(mod: tuple[str, ...]) -> str:
    return "::".join(("crate", *mod))


def main() -> int:
    root = sys.argv[1] if len(sys.argv) > 1 else "crates/trunk-kinematics/src"
    edges = Crate(root).edges()
    found = loops(edges)
    for comp in found:
        print("loop: " + ", ".join(name(m) for m in comp))
        for a in comp:
            for b in sorted(edges[a] & set(comp)):
                print(f"    {name(a)} -> {name(b)}")
    print(f"{len(edges)} modules, {sum(map(len, edges.values()))} edges, {len(found)} loops")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
