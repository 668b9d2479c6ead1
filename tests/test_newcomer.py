"""What a new user meets first: the install and quick start of the README and the docs, results
that pickle, index and compare like the values they hold, and robots that say what they are."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).parents[1]
README = ROOT / "README.md"
EXAMPLE = ROOT / "crates" / "trunk-kinematics" / "examples" / "quick_start.rs"
PAGES = [README, ROOT / "crates" / "trunk-kinematics" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def blocks(path: Path, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", path.read_text(encoding="utf-8"), re.DOTALL)


# --- The Rust install and quick start ---------------------------------------------------------


def test_the_rust_dependency_lines_name_the_repository_not_a_registry_version() -> None:
    """The crate is not on crates.io: every `trunk-kinematics = ...` line of the pages is a git or
    a path dependency, and no page links docs.rs or tells to `cargo add` it from the registry."""
    seen = 0
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        assert "docs.rs" not in text, page
        assert not re.search(r"cargo add trunk-kinematics(?! --git)", text), page
        for block in blocks(page, "toml"):
            for line in block.splitlines():
                line = line.lstrip("# ")
                if line.startswith("trunk-kinematics ="):
                    seen += 1
                    value = line.split("=", 1)[1].strip()
                    assert re.fullmatch(r"\{ (git|path) = \"[^\"]+\" \}", value), (page, line)
    assert seen >= 4


def test_the_readme_rust_quick_start_is_the_example_program() -> None:
    """The README shows `examples/quick_start.rs` (which `cargo test` compiles and `cargo run
    --example quick_start` runs) as it is, without its first doc line."""
    (rust,) = blocks(README, "rust")
    source = EXAMPLE.read_text(encoding="utf-8")
    assert source.startswith("//! ")
    assert rust == source.split("\n", 2)[2]
    assert "fn main() -> Result<(), trunk_kinematics::Error>" in rust
    assert "cargo run -p trunk-kinematics --example quick_start" in README.read_text(
        encoding="utf-8"
    ).replace("\n", " ")


def test_no_page_shows_doctest_scaffolding() -> None:
    """Hidden doctest lines (`# Ok::<...>`, `# fn main`) are shown literally by mkdocs and
    GitHub: every Rust block of the pages is a whole program with its own `fn main`."""
    for page in PAGES:
        for block in blocks(page, "rust"):
            assert not re.search(r"^\s*# ", block, re.MULTILINE), page
            assert "fn main()" in block, page
