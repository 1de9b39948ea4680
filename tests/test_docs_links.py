"""Every relative link in README.md and docs/**/*.md resolves: the file exists, and an
``#anchor`` names a heading of the target as GitHub slugs it."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
DOCS = sorted([ROOT / "README.md", *(ROOT / "docs").rglob("*.md")])
FENCE = re.compile(r"^(```|~~~).*?^\1[^\n]*$", re.M | re.S)
CODE = re.compile(r"(`+).+?\1", re.S)
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
HEADING = re.compile(r"^#{1,6}[ \t]+(.+?)[ \t#]*$", re.M)


def slug(heading: str) -> str:
    """GitHub's anchor for a heading: its rendered text lowercased, punctuation dropped
    (word characters, hyphens and spaces kept), spaces made hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link's text only
    text = text.replace("`", "").replace("*", "").lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    """The anchors of a Markdown file's headings (repeats get -1, -2, ... as on GitHub)."""
    seen: dict[str, int] = {}
    found = set()
    for heading in HEADING.findall(FENCE.sub("", path.read_text(encoding="utf-8"))):
        base = slug(heading)
        n = seen.get(base, 0)
        seen[base] = n + 1
        found.add(base if n == 0 else f"{base}-{n}")
    return found


def links(path: Path) -> list[str]:
    """The link targets of a Markdown file, outside code blocks and code spans."""
    text = CODE.sub("", FENCE.sub("", path.read_text(encoding="utf-8")))
    return LINK.findall(text)


def broken(path: Path) -> list[str]:
    """The relative links of ``path`` that do not resolve, each with the reason."""
    faults = []
    for target in links(path):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        file, _, anchor = target.partition("#")
        dest = (path.parent / file).resolve() if file else path
        if not dest.exists():
            faults.append(f"{target}: no file {dest.name}")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            faults.append(f"{target}: no heading with anchor #{anchor} in {dest.name}")
    return faults


def test_slug_follows_github() -> None:
    # worked out by hand from GitHub's rule, on headings of these docs
    assert slug("Prototype maps (3.3) — `cogarch/model/maps.py`") == (
        "prototype-maps-33--cogarchmodelmapspy")
    assert slug("Sensitivity of the constants (the thesis's 4.3, redone)") == (
        "sensitivity-of-the-constants-the-thesiss-43-redone")
    assert slug("### `follow_within`".lstrip("# ")) == "follow_within"
    assert slug("The goals of near-optimal driving (issue 11), where they stand") == (
        "the-goals-of-near-optimal-driving-issue-11-where-they-stand")


def test_broken_links_are_found(tmp_path: Path) -> None:
    (tmp_path / "b.md").write_text("# Two words\n\n## Two words\n", encoding="utf-8")
    page = tmp_path / "a.md"
    page.write_text(
        "[ok](b.md#two-words) [repeat](b.md#two-words-1) [self](#here) `[code](x.md)`\n"
        "[gone](c.md) [no anchor](b.md#three) ![img](pic.png) [web](https://x.org/y)\n\n"
        "# Here\n\n```\n[fenced](d.md)\n```\n",
        encoding="utf-8",
    )
    assert [f.split(":")[0] for f in broken(page)] == ["c.md", "b.md#three", "pic.png"]


@pytest.mark.parametrize("path", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(path: Path) -> None:
    faults = broken(path)
    assert not faults, f"{path.relative_to(ROOT)}: " + "; ".join(faults)
