"""The repository's own text: no merge left its conflict markers in the docs, code, aircraft or
experiments (one did in docs/scale-out.md, unnoticed for a round)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TEXT = {".md", ".py", ".xml", ".xsd", ".yaml", ".yml", ".toml", ".txt", ".cfg", ".ini", ".sh"}
#: A conflict's opening and closing lines (its middle "=======" alone is also a Markdown rule).
MARKERS = ("<" * 7 + " ", ">" * 7 + " ")


def conflict_lines(root: Path) -> list[str]:
    """``path:line`` of every line under ``root`` that opens or closes a merge conflict, in the
    project's text files (hidden directories, run directories and build metadata left out)."""
    found = []
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root)
        if any(p.startswith(".") or p == "runs" or p.endswith(".egg-info") for p in rel.parts[:-1]):
            continue
        if not path.is_file() or path.suffix not in TEXT:
            continue
        for k, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if line.startswith(MARKERS):
                found.append(f"{rel}:{k}")
    return found


def test_no_merge_conflict_markers() -> None:
    assert conflict_lines(ROOT) == []


def test_a_conflict_marker_is_found(tmp_path: Path) -> None:
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "a.md").write_text("text\n" + MARKERS[0] + "HEAD\nours\n=======\ntheirs\n" + MARKERS[1] + "b\n")
    (tmp_path / ".git").mkdir()
    (tmp_path / ".git" / "x.md").write_text(MARKERS[0] + "HEAD\n")  # not the project's text
    assert conflict_lines(tmp_path) == ["docs/a.md:2", "docs/a.md:6"]
