"""The documentation resolves: design references, section names and relative links.

- Every design reading cited as ``D<n>`` in a comment, docstring or string of the Rust and
  Python sources (crates/, fuzz/, python/, tests/, benchmarks/) or in the Markdown pages has
  a heading in docs/design.md, and docs/design.md defines D1, D2, ... once each, in order.
- Every section cited by name (``DESIGN "The planners"``) or by anchor
  (``docs/design.md#d4-step-cost``) is a heading of docs/design.md.
- Nothing cites the design or style notes that live outside the repository (their file
  names, or a numbered style habit): a fresh clone must explain itself.
- Every relative link of README.md, CHANGELOG.md and docs/ points at a file that exists, and
  a ``#fragment`` into a Markdown file names one of its headings.
- docs/README.md lists every page of docs/.
"""

from __future__ import annotations

import io
import re
import tokenize
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.helpers import REPO

DESIGN = REPO / "docs" / "design.md"
SOURCE_DIRS = ("crates", "fuzz", "python", "tests", "benchmarks")
SKIP_PARTS = {"target", "__pycache__", "node_modules"}


def _walk(root: Path, suffixes: tuple[str, ...]) -> Iterator[Path]:
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(REPO).parts
        if any(part.startswith(".") or part in SKIP_PARTS for part in rel[:-1]):
            continue
        if p.is_file() and p.suffix in suffixes:
            yield p


def source_files() -> list[Path]:
    files: list[Path] = []
    for d in SOURCE_DIRS:
        if (REPO / d).is_dir():
            files.extend(_walk(REPO / d, (".rs", ".py")))
    return files


def markdown_files() -> list[Path]:
    top = [REPO / "README.md", REPO / "CHANGELOG.md"]
    return [p for p in top if p.is_file()] + list(_walk(REPO / "docs", (".md",)))


# ------------------------------------------------------------------ comments and strings

_RUST_TEXT = re.compile(
    r"//[^\n]*"  # line and doc comments
    r"|/\*[\s\S]*?\*/"  # block comments
    r'|b?"(?:\\.|[^"\\])*"'  # string literals
    r"|b?'(?:\\.|[^'\\])'"  # char literals, consumed so that '"' opens no string
)


def prose(path: Path) -> Iterator[tuple[int, str]]:
    """(line, text) of every comment and string literal of a source file (the whole text of
    a Markdown page): the places where a design reference is prose, not code."""
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".md":
        yield from enumerate(text.splitlines(), 1)
    elif path.suffix == ".rs":
        for m in _RUST_TEXT.finditer(text):
            if m.group().startswith("'"):
                continue
            yield text.count("\n", 0, m.start()) + 1, m.group()
    else:
        wanted = {tokenize.COMMENT, tokenize.STRING}
        if hasattr(tokenize, "FSTRING_MIDDLE"):  # Python >= 3.12 splits f-strings
            wanted.add(tokenize.FSTRING_MIDDLE)
        for tok in tokenize.generate_tokens(io.StringIO(text).readline):
            if tok.type in wanted:
                yield tok.start[0], tok.string


def _where(path: Path, line: int) -> str:
    return f"{path.relative_to(REPO)}:{line}"


# ------------------------------------------------------------------ docs/design.md

_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
_FENCE = re.compile(r"^\s*(```|~~~)")


def headings(path: Path) -> list[str]:
    """The heading texts of a Markdown page, outside fenced code."""
    out, fenced = [], False
    for line in path.read_text(encoding="utf-8").splitlines():
        if _FENCE.match(line):
            fenced = not fenced
            continue
        m = None if fenced else _HEADING.match(line)
        if m:
            out.append(m.group(2))
    return out


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: markup dropped, lower case, punctuation removed, spaces
    to hyphens."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link keeps its text
    text = text.lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    seen: dict[str, int] = {}
    out = set()
    for h in headings(path):
        base = slug(h)
        n = seen.get(base, 0)
        seen[base] = n + 1
        out.add(base if n == 0 else f"{base}-{n}")
    text = path.read_text(encoding="utf-8")
    out.update(re.findall(r"""<a\s+(?:id|name)=["']([^"']+)["']""", text))
    return out


def design_numbers() -> list[int]:
    """The D-numbers that docs/design.md defines, in the order of their headings."""
    return [int(m.group(1)) for h in headings(DESIGN) if (m := re.match(r"D(\d+)\b", h))]


def test_design_defines_each_reading_once_in_order() -> None:
    numbers = design_numbers()
    assert numbers, "docs/design.md has no D<n> headings"
    assert numbers == list(range(1, len(numbers) + 1)), numbers


_D_REF = re.compile(r"\bD(\d+)\b")
_D_RANGE = re.compile(r"\bD(\d+)\s*(?:–|-|—|…|\.\.\.?)\s*D(\d+)\b")


def design_references() -> Iterator[tuple[str, int]]:
    """(place, n) of every ``D<n>`` in the sources and pages; a range ``D7–D10`` cites every
    number in it."""
    for path in source_files() + markdown_files():
        for line, text in prose(path):
            for m in _D_RANGE.finditer(text):
                lo, hi = int(m.group(1)), int(m.group(2))
                for n in range(lo, hi + 1) if lo <= hi else (lo, hi):
                    yield _where(path, line), n
            for m in _D_REF.finditer(text):
                yield _where(path, line), int(m.group(1))


def test_every_design_reference_has_a_heading() -> None:
    defined = set(design_numbers())
    refs = list(design_references())
    assert len(refs) > 100, "the scan found almost no design references: is it broken?"
    missing = [f"{place}: D{n}" for place, n in refs if n not in defined]
    assert not missing, "D-numbers without a heading in docs/design.md:\n" + "\n".join(missing)


_SECTION_REF = re.compile(r'\b(?:DESIGN|design\.md)\s+"([^"\n]+)"')
_ANCHOR_REF = re.compile(r"\bdesign\.md#([\w\-]+)")


def test_every_cited_design_section_exists() -> None:
    names = {h.replace("`", "").strip().lower() for h in headings(DESIGN)}
    found = anchors(DESIGN)
    bad, cited = [], 0
    for path in source_files() + markdown_files():
        for line, text in prose(path):
            for m in _SECTION_REF.finditer(text):
                if not re.search(r"\w", m.group(1)):
                    continue  # the form itself, e.g. `DESIGN "…"`, names no section
                cited += 1
                if m.group(1).strip().lower() not in names:
                    bad.append(f'{_where(path, line)}: section "{m.group(1)}"')
            for m in _ANCHOR_REF.finditer(text):
                cited += 1
                if m.group(1) not in found:
                    bad.append(f"{_where(path, line)}: anchor #{m.group(1)}")
    assert cited, "no section of docs/design.md is cited anywhere: is the scan broken?"
    assert not bad, "cited sections missing from docs/design.md:\n" + "\n".join(bad)


# ------------------------------------------------------------------ notes outside the repository

#: References to the design and style notes kept outside the repository.
OUTSIDE_NOTES = [
    (re.compile(r"DESIGN\.md"), "the shared design note: cite docs/design.md"),
    (re.compile(r"\bSTYLE\b"), "the shared style note: say the reason in a few words"),
    (re.compile(r"\bshared/(?:DESIGN|STYLE)\b"), "a note outside the repository"),
]


def test_nothing_cites_the_notes_outside_the_repository() -> None:
    me = Path(__file__).resolve()
    places = []
    texts = [p for p in source_files() if p.resolve() != me] + markdown_files()
    for extra in ("Makefile", "pyproject.toml", "Cargo.toml"):
        if (REPO / extra).is_file():
            texts.append(REPO / extra)
    for path in texts:
        if path.suffix in (".rs", ".py", ".md"):
            lines = prose(path)
        else:
            lines = enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        for line, text in lines:
            for pattern, why in OUTSIDE_NOTES:
                if pattern.search(text):
                    places.append(f"{_where(path, line)}: {why}")
    assert not places, "references to notes a fresh clone does not have:\n" + "\n".join(
        sorted(set(places))
    )


# ------------------------------------------------------------------ links

_CODE_SPAN = re.compile(r"`[^`\n]*`")
_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_REF_DEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s|$)")


def links(path: Path) -> Iterator[tuple[int, str]]:
    """(line, target) of every link and image of a Markdown page, outside code."""
    fenced = False
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if _FENCE.match(line):
            fenced = not fenced
            continue
        if fenced:
            continue
        line = _CODE_SPAN.sub("", line)
        for m in _LINK.finditer(line):
            yield n, m.group(1)
        m = _REF_DEF.match(line)
        if m:
            yield n, m.group(1)


def _is_external(target: str) -> bool:
    return bool(re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target))


@pytest.mark.parametrize("page", markdown_files(), ids=lambda p: str(p.relative_to(REPO)))
def test_relative_links_resolve(page: Path) -> None:
    bad = []
    for line, target in links(page):
        if _is_external(target):
            continue
        file_part, _, fragment = target.partition("#")
        dest = (page.parent / file_part).resolve() if file_part else page
        if not dest.exists():
            bad.append(f"{_where(page, line)}: {target} (no such file)")
        elif fragment and dest.suffix == ".md" and fragment not in anchors(dest):
            bad.append(f"{_where(page, line)}: {target} (no heading #{fragment})")
    assert not bad, "broken links:\n" + "\n".join(bad)


def test_docs_index_lists_every_page() -> None:
    index = REPO / "docs" / "README.md"
    linked = {
        (index.parent / t.partition("#")[0]).resolve()
        for _, t in links(index)
        if not _is_external(t) and t.partition("#")[0]
    }
    pages = [p for p in (REPO / "docs").glob("*.md") if p.name != "README.md"]
    missing = [p.name for p in pages if p.resolve() not in linked]
    assert not missing, f"docs/README.md does not list: {missing}"


# ------------------------------------------------------------------ the checks can fail


def test_the_checks_catch_what_they_look_for(tmp_path: Path) -> None:
    page = tmp_path / "p.md"
    page.write_text(
        "# A page\n\n## D3 Surface\n\nSee [x](missing.md), [y](#a-page), `[z](no.md)`.\n"
        "```\n[w](fenced.md)\n```\n[ref]: other.md\n",
        encoding="utf-8",
    )
    assert [t for _, t in links(page)] == ["missing.md", "#a-page", "other.md"]
    assert anchors(page) >= {"a-page", "d3-surface"}
    assert slug("Table 2: 3D-A* and TA-A*") == "table-2-3d-a-and-ta-a"
    src = tmp_path / "m.rs"
    src.write_text('let c = \'"\'; // D4 cost\nlet d4 = D9; let s = "D7";\n', encoding="utf-8")
    assert [t for _, t in prose(src)] == ["// D4 cost", '"D7"']
    py = tmp_path / "m.py"
    py.write_text('D2 = 1  # D5\nx = "D6–D8"\n', encoding="utf-8")
    assert [t for _, t in prose(py)] == ["# D5", '"D6–D8"']
    assert [(int(a), int(b)) for a, b in _D_RANGE.findall("D6–D8")] == [(6, 8)]
