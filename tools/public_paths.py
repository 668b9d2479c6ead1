"""Every public path of a Rust crate's items, and the items that have more than one.

    python tools/public_paths.py [crates/trunk-kinematics/src] [--list]

A module is public if it is declared `pub mod` in a public module (the crate root is public).
Its public paths are its own `pub` items (not those of `impl` blocks) and its `pub use`
re-exports, each followed to the item it names. An item reachable at two paths (a type at the
crate root and again in its public module, say) is listed with its paths. Test code is left
out, as in `module_cycles.py`. `--list` prints every path. Exits with status 1 if an item has
more than one path, 0 otherwise.
"""

from __future__ import annotations

import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import module_cycles  # noqa: E402
from module_cycles import IDENT, Crate, expand  # noqa: E402


def strip(src: str) -> str:
    """The source without comments, string and char literals (a raw string starts a token; an
    escape may be a line's end)."""
    src = re.sub(r"/\*.*?\*/", " ", src, flags=re.S)
    src = re.sub(r"//[^\n]*", " ", src)
    src = re.sub(r'(?<![A-Za-z0-9_])r(#*)"(?:.|\n)*?"\1', '""', src)
    src = re.sub(r'"(?:\\[\s\S]|[^"\\])*"', '""', src)
    return re.sub(r"'(?:\\.|[^'\\\n])'", "' '", src)


module_cycles.strip = strip  # (what `Crate` reads the sources with)

Item = tuple[tuple[str, ...], str]

KINDS = r"struct|enum|fn|const|static|type|trait|union"


def own_items(src: str) -> list[str]:
    """The names of a module's own `pub` items (those of `impl` blocks left out)."""
    outside, i = [], 0
    for m in re.finditer(r"(?m)^[ \t]*(?:unsafe\s+)?impl\b[^;{]*\{", src):
        if m.start() < i:
            continue
        outside.append(src[i : m.start()])
        depth, j = 1, m.end()
        while j < len(src) and depth:
            depth += (src[j] == "{") - (src[j] == "}")
            j += 1
        i = j
    outside.append(src[i:])
    return re.findall(rf"\bpub\s+(?:unsafe\s+)?(?:{KINDS})\s+({IDENT})", "".join(outside))


def public_modules(crate: Crate) -> list[tuple[str, ...]]:
    out, todo = [], [()]
    while todo:
        mod = todo.pop()
        out.append(mod)
        for child in sorted(crate.children(mod)):
            if re.search(rf"(?<![\w)])pub\s+mod\s+{child}\s*;", crate.src[mod]):
                todo.append(mod + (child,))
    return sorted(out)


def resolve(crate: Crate, path: list[str], depth: int = 0) -> Item | None:
    """The item a path names (re-exports followed), or None (another crate's, or a module)."""
    k = max((k for k in range(len(path) + 1) if tuple(path[:k]) in crate.src), default=0)
    mod, rest = tuple(path[:k]), path[k:]
    if len(rest) != 1:
        return None
    target = crate.uses.get(mod, {}).get(rest[0])
    if target is not None and depth < 20 and target != path:
        return resolve(crate, target, depth + 1)
    return (mod, rest[0])


def paths(crate: Crate, name: str) -> dict[Item, list[str]]:
    found: dict[Item, list[str]] = {}
    for mod in public_modules(crate):
        src = crate.src[mod]
        where = "::".join((name, *mod))
        for item in own_items(src):
            found.setdefault((mod, item), []).append(f"{where}::{item}")
        for m in re.finditer(r"(?<![\w)])pub\s+use\s+([^;]*);", src):
            for segs, alias in expand(m.group(1)):
                absolute = crate.absolute(mod, segs)
                item = resolve(crate, absolute) if absolute is not None else None
                if item is not None:
                    found.setdefault(item, []).append(f"{where}::{alias}")
    return found


def main() -> int:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    root = args[0] if args else "crates/trunk-kinematics/src"
    name = os.path.basename(os.path.dirname(os.path.abspath(root))).replace("-", "_")
    found = paths(Crate(root), name)
    if "--list" in sys.argv:
        for where in sorted(p for ps in found.values() for p in ps):
            print(where)
    twice = sorted(sorted(ps) for ps in found.values() if len(ps) > 1)
    total = sum(len(ps) for ps in found.values())
    print(f"{len(found)} public items at {total} paths; {len(twice)} at more than one")
    for ps in twice:
        print("  " + " = ".join(ps))
    return 1 if twice else 0


if __name__ == "__main__":
    sys.exit(main())
