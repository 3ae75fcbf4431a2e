#!/usr/bin/env python3
"""Checks the user documentation: README.md has at most 200 lines, and every relative link or
image in README.md and docs/**/*.md resolves to a file inside the repository (and a `#anchor`
to a heading of that file, with GitHub's slugs). Links to the web (http, https, mailto) are not
followed; an absolute path, or a relative one that leaves the repository, is an error.

usage: check_links.py SOURCE_DIR
"""
import pathlib
import re
import sys
import urllib.parse

MAX_README_LINES = 200  # the README is a user's entry point; the details live in docs/

src = pathlib.Path(sys.argv[1]).resolve()
problems = []

FENCE = re.compile(r"^\s*(```|~~~)")
INLINE_CODE = re.compile(r"`+[^`]*`+")
# [text](target "title") and ![alt](target); the text may hold one level of brackets.
INLINE_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+\"[^\"]*\")?\s*\)")
REF_DEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+\"[^\"]*\")?\s*$")
HTML_REF = re.compile(r"<(?:a|img)\b[^>]*?\b(?:href|src)\s*=\s*\"([^\"]*)\"", re.I)
HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")


def prose_lines(text):
    """Yields (line number, line) outside fenced code blocks."""
    fenced = False
    for n, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            yield n, line


def slug(heading):
    """GitHub's anchor for a heading: rendered text, lower case, punctuation dropped, spaces
    to hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link renders as its text
    text = re.sub(r"<[^>]+>", "", text)  # inline HTML tags
    text = text.replace("`", "").lower()
    text = "".join(c for c in text if c.isalnum() or c in " -_")
    return text.replace(" ", "-")


anchors_cache = {}


def anchors(path):
    if path not in anchors_cache:
        seen = {}
        result = set()
        for _, line in prose_lines(path.read_text(encoding="utf-8")):
            m = HEADING.match(line)
            if not m:
                continue
            base = slug(m.group(2))
            count = seen.get(base, 0)
            seen[base] = count + 1
            result.add(base if count == 0 else f"{base}-{count}")
        anchors_cache[path] = result
    return anchors_cache[path]


def check_target(md, n, target):
    where = f"{md.relative_to(src)}:{n}"
    if not target or re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):
        if re.match(r"^(https?|mailto):", target, re.I) or not target:
            return  # the web is not checked here
        problems.append(f"{where}: link to {target}: only relative links, http(s) and mailto")
        return
    path_part, _, anchor = target.partition("#")
    path_part = urllib.parse.unquote(path_part)
    if path_part.startswith("/"):
        problems.append(f"{where}: link to {target}: an absolute path (use a path relative to "
                        f"{md.relative_to(src)})")
        return
    dest = (md.parent / path_part).resolve() if path_part else md
    if dest != src and src not in dest.parents:
        problems.append(f"{where}: link to {target} points outside the repository")
        return
    if not dest.exists():
        problems.append(f"{where}: link to {target}: no such file {dest.relative_to(src)}")
        return
    if anchor:
        if dest.is_dir() or dest.suffix.lower() != ".md":
            problems.append(f"{where}: link to {target}: an anchor into a file that is not "
                            f"Markdown")
        elif urllib.parse.unquote(anchor).lower() not in anchors(dest):
            problems.append(f"{where}: link to {target}: {dest.relative_to(src)} has no heading "
                            f"with the anchor #{anchor}")


readme = src / "README.md"
if not readme.is_file():
    problems.append("README.md is missing")
    files = []
else:
    lines = len(readme.read_text(encoding="utf-8").splitlines())
    if lines > MAX_README_LINES:
        problems.append(f"README.md has {lines} lines; at most {MAX_README_LINES} "
                        f"(move the details to docs/)")
    files = [readme]
files += sorted((src / "docs").rglob("*.md"))

links = 0
for md in files:
    for n, line in prose_lines(md.read_text(encoding="utf-8")):
        prose = INLINE_CODE.sub("", line)
        targets = [m.group(1) for m in INLINE_LINK.finditer(prose)]
        targets += [m.group(1) for m in HTML_REF.finditer(prose)]
        m = REF_DEF.match(prose)
        if m:
            targets.append(m.group(1))
        for target in targets:
            links += 1
            check_target(md, n, target)

if problems:
    print("\n".join(problems))
    sys.exit(1)
print(f"docs: {links} links in {len(files)} files resolve inside the repository; "
      f"README.md within {MAX_README_LINES} lines")
