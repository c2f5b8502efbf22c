#!/usr/bin/env python3
"""The documentation's shape (issue 29 item 5), one check a mode:

readme_length       README.md, the newcomer's entry point, is at most 150 lines, and what its
                    first screen says of its two commands holds: scripts/demo and scripts/test
                    exist, and each installs what is missing and builds before it runs
                    (gyrocal_ensure_packages, gyrocal_build of scripts/lib/common.sh).
links_stay_inside   every Markdown link of README.md and docs/*.md names a file of the
                    repository (and, with #anchor, a heading of it); none leaves it (no URL,
                    no path above the repository), and nothing cites the specification
                    outside the repository: its digest is docs/spec.md.
citations_resolve   every `docs/FILE.md "Section"` the code, tests, scripts, configs and man
                    pages cite names a heading of FILE (or a bold paragraph's lead), and every
                    older `README "Section"` names one in README.md or docs/ (issue 29 moved
                    the README's sections there; such a citation is printed with its file).

usage: docs_test.py SOURCE_DIR readme_length|links_stay_inside|citations_resolve"""

import os
import re
import subprocess
import sys

MAX_README_LINES = 150


def markdown_files(root):
    docs = os.path.join(root, "docs")
    return [os.path.join(root, "README.md")] + sorted(
        os.path.join(docs, f) for f in os.listdir(docs) if f.endswith(".md"))


def outside_fences(text):
    """The lines of a Markdown text that are not inside ``` fences, with their numbers."""
    fence = False
    for number, line in enumerate(text.split("\n"), start=1):
        if line.startswith("```"):
            fence = not fence
            continue
        if not fence:
            yield number, line


def anchor(title):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    a = title.strip().lower().replace("`", "")
    a = re.sub(r"[^\w\- ]", "", a)
    return a.replace(" ", "-")


def sections(path):
    """A Markdown file's headings and bold paragraph leads (`**The journal's chain**.`)."""
    names = []
    for _, line in outside_fences(open(path, encoding="utf-8").read()):
        head = re.match(r"^#+ (.*)", line)
        if head:
            names.append(head.group(1).strip())
        names += [b.strip().rstrip(".") for b in re.findall(r"\*\*([^*]+?)\*\*", line)]
    return names


def names(cited, heading):
    """A citation names a heading by its words, without the backticks or a tail after ':' or
    ' (' ("The web console" for "The web console: HTTP, tokens, metrics and alerts")."""
    c, h = cited.replace("`", "").strip(), heading.replace("`", "").strip()
    return c == h or h.startswith(c + ":") or h.startswith(c + " (")


def readme_length(root):
    text = open(os.path.join(root, "README.md"), encoding="utf-8").read()
    lines = text.count("\n")
    problems = []
    if lines > MAX_README_LINES:
        problems.append(f"README.md: {lines} lines, more than {MAX_README_LINES}")
    for command in ("scripts/demo", "scripts/test"):
        if command not in text:
            problems.append(f"README.md: does not name {command}")
            continue
        script = open(os.path.join(root, command), encoding="utf-8").read()
        for step in ("gyrocal_ensure_packages", "gyrocal_build"):
            if not re.search(r"^\s*" + step + r"\b", script, re.M):
                problems.append(f"{command}: no longer runs {step}, which README.md says it does")
    return problems, f"README.md: {lines} lines"


def links_stay_inside(root):
    problems, count = [], 0
    top = os.path.realpath(root)
    for path in markdown_files(root):
        rel = os.path.relpath(path, root)
        text = open(path, encoding="utf-8").read()
        if re.search(r"shared/spec|/work/", text):
            problems.append(f"{rel}: cites a file outside the repository (the specification "
                            "is docs/spec.md)")
        for number, line in outside_fences(text):
            # Inline code is not a link: `[start_s, start_s + duration_s)` is an interval.
            plain = re.sub(r"`[^`]*`", "", line)
            for target in re.findall(r"\]\(([^)\s]+)\)", plain):
                count += 1
                where = f"{rel}:{number}: ({target})"
                if re.match(r"^[a-z]+:", target):
                    problems.append(f"{where}: a link out of the repository")
                    continue
                file, _, frag = target.partition("#")
                dest = os.path.realpath(os.path.join(os.path.dirname(path), file)) if file \
                    else os.path.realpath(path)
                if not (dest == top or dest.startswith(top + os.sep)):
                    problems.append(f"{where}: leaves the repository")
                elif not os.path.exists(dest):
                    problems.append(f"{where}: no such file")
                elif frag and dest.endswith(".md") and \
                        frag not in {anchor(s) for s in sections(dest)}:
                    problems.append(f"{where}: {os.path.basename(dest)} has no heading #{frag}")
    return problems, f"{count} links, each inside the repository"


def citations_resolve(root):
    files = subprocess.run(["git", "-C", root, "ls-files"], capture_output=True, text=True,
                           check=True).stdout.split()
    docs = {os.path.basename(p): sections(p) for p in markdown_files(root)}
    every = [s for ss in docs.values() for s in ss]
    # `docs/FILE.md "Section"` or `README "Section"`, the section's words possibly wrapped onto
    # the next comment line (a leading //, # or * and spaces).
    lead = r"\s*(?://+|#+|\*)?[ \t]*"
    cite = re.compile(r'(docs/[\w.-]+\.md|README)\s*(?:(?://|#|\*)[ \t]*)?\\?"'
                      r'((?:[^"\\\n]|\n' + lead + r')+?)\\?"')
    problems, count, old = [], 0, []
    for rel in files:
        # (This test and docs/index.md describe the form, with FILE and Section as placeholders.)
        if rel.startswith(("tests/fuzz/corpus/", "docs/", "data/dcc/", "tests/unit/docs/")) or \
                rel.endswith("README.md"):
            continue
        path = os.path.join(root, rel)
        try:
            text = open(path, encoding="utf-8").read()
        except (UnicodeDecodeError, IsADirectoryError, FileNotFoundError):
            continue
        for m in cite.finditer(text):
            where, section = m.group(1), re.sub(r"\n" + lead, " ", m.group(2)).strip()
            number = text.count("\n", 0, m.start()) + 1
            count += 1
            if where == "README":
                if not any(names(section, s) for s in every):
                    problems.append(f'{rel}:{number}: README "{section}": no such section '
                                    "in README.md or docs/")
                else:
                    home = [f for f, ss in docs.items() if any(names(section, s) for s in ss)]
                    old.append(f'{rel}:{number}: README "{section}" is in docs/{home[0]}')
                continue
            file = os.path.basename(where)
            if file not in docs:
                problems.append(f'{rel}:{number}: {where}: no such file')
            elif not any(names(section, s) for s in docs[file]):
                problems.append(f'{rel}:{number}: {where} "{section}": no such section')
    for line in old:
        print(line)
    return problems, f"{count} citations of a section, each naming one that exists"


def main():
    root, check = sys.argv[1], sys.argv[2]
    problems, summary = {"readme_length": readme_length, "links_stay_inside": links_stay_inside,
                         "citations_resolve": citations_resolve}[check](root)
    for p in problems:
        print(p)
    if problems:
        raise SystemExit(1)
    print(summary)


if __name__ == "__main__":
    main()
