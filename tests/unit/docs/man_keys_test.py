#!/usr/bin/env python3
"""Every key a manual page documents is a key its parser reads, and every key the parser reads
is documented there (issue 29 item 5: each key documented once, in the man pages, and a test
that the copies agree). The parser's keys come from the parser itself (key_census, which runs
it with the key census set); the documented keys are read from the scdoc source by the rule
below, which the manual pages keep.

The rule. In a page's key sections, a *key line* is a line whose text, after its leading tabs,
begins with a bold key: `*name*`, `*name:*`, `*name: {a, b?, c: x|y}*` or `*name: [{a, b}]*`.
A key line lists keys separated by ", " or " and ", each optionally followed by an argument
(`_PATH_`) or a parenthesis; the list ends at the end of the line, or at the first other text
after a key written with its colon. A line whose first bold word has no colon and is followed
by other text (`*true* when ...`) is prose, not a key line, and so is a list ending " or *word*" (a choice
of values: `*up*, *north* or *west*`). The keys inside braces are the
keys of that key's mapping (`[{...}]`: of each item of its list); a brace span starting a line
(`*{ cert: FILE, key: FILE }*`) or inside prose (`At most 16 of *{ url: ..., timeout_s: 5 }*`)
gives the keys of the key above it. A key line's depth is its number of leading tabs; a line at
depth d belongs to each key of the key line (or lines, a list over several) at depth d - 1
above it.

usage: man_keys_test.py KEY_CENSUS SOURCE_DIR gyrocald.yaml|station|laboratory|procedure|archive.yaml"""

import re
import subprocess
import sys

# Which page, which of its sections, and the name the keys are given under.
PAGES = {
    "gyrocald.yaml": ("man/gyrocald.yaml.5.scd", {"KEYS": ""}),
    "station": ("man/gyrocal-station.5.scd", {"KEYS": ""}),
    "laboratory": ("man/gyrocal-station.5.scd", {"LABORATORY FILE": ""}),
    "procedure": ("man/gyrocal-procedure.5.scd", {"KEYS": "", "STEPS": "steps"}),
    "archive.yaml": ("man/gyrocal-archive.8.scd", {"CONFIGURATION": ""}),
}

IDENT = r"[a-z_][a-z0-9_]*"
ITEM = re.compile(r"\*(" + IDENT + r")(:?)(\s*(\{[^}]*\}|\[\{[^}]*\}\]|\[[^\]]*\]))?\*")
BRACE = re.compile(r"\*\s*\[?\{([^}]*)\}\]?\s*\*")


def brace_keys(inner):
    """`a, b?, c: x|y` -> [a, b, c]; what is not `ident`, `ident?` or `ident: ...` is a value."""
    keys = []
    for part in re.split(r",\s*", inner.strip()):
        m = re.match(r"^(" + IDENT + r")\??(\s*:.*)?$", part.strip())
        if m:
            keys.append(m.group(1))
        elif re.match(r"^" + IDENT + r"(\|" + IDENT + r")+\??$", part.strip()):
            keys += part.strip().rstrip("?").split("|")  # `run|steps`: either key
    return keys


def parse_key_line(text):
    """The keys of a key line, each with the keys of its braces; None when it is no key line."""
    pos, keys = 0, []
    while True:
        m = ITEM.match(text, pos)
        if not m:
            return keys or None
        name, colon, braces = m.group(1), m.group(2), m.group(4)
        children = brace_keys(braces[braces.index("{") + 1:braces.index("}")]) \
            if braces and "{" in braces else []
        keys.append((name, children))
        pos = m.end()
        arg = re.match(r"\s*(_[^_]+_|\([^)]*(\)|$))", text[pos:])
        if arg:
            pos += arg.end()
        rest = text[pos:]
        if re.match(r"^\s+or\s+\*", rest):
            return None  # `*up*, *north* or *west*`: a choice of values, not keys
        sep = re.match(r"^(,\s*(and\s+)?|\s+and\s+|\s*\|\s*)(?=\*)", rest)
        if sep:
            pos += sep.end()
            continue
        if re.match(r"^[.,]?\s*$", rest):
            return keys
        # Other text after a key: a definition (`*name:*`, `*name*:`) goes on in prose; a bold
        # word without its colon followed by prose is a value (`*true* when ...`).
        if colon or rest.startswith(":") or len(keys) > 1:
            return keys
        return None


def documented(path, sections):
    """{key path: line number} of the keys the page documents in `sections`."""
    lines = open(path, encoding="utf-8").read().replace("\\*", "").split("\n")
    # A bold span broken over two lines (`*compensation: {mode:` / `none|...}*`) is one line.
    joined, numbers, i = [], [], 0
    while i < len(lines):
        line, number = lines[i], i + 1
        while line.count("*") % 2 == 1 and i + 1 < len(lines):
            i += 1
            line += " " + lines[i].strip()
        joined.append(line)
        numbers.append(number)
        i += 1
    keys = {}
    prefix = None
    parents = {}  # depth -> the key paths a line at depth + 1 belongs to
    previous = None  # (depth, was a key line) of the line before, None after a blank one
    for line, number in zip(joined, numbers):
        head = re.match(r"^# (.*)", line)
        if head:
            prefix = sections.get(head.group(1).strip())
            parents, previous = {}, None
            continue
        if prefix is None or not line.strip():
            previous = None
            continue
        depth = len(line) - len(line.lstrip("\t"))
        text = line.strip()
        owners = [prefix] if depth == 0 else parents.get(depth - 1)
        for d in [d for d in parents if d >= depth]:
            del parents[d]
        # A key line starts its paragraph, or goes on from a key line (a list over two lines):
        # a bold word that begins a wrapped line of prose is prose.
        starts = previous is None or previous[0] < depth or previous[1]
        found = parse_key_line(text) if text.startswith("*") and starts else None
        if found and previous is not None and previous[1] and previous[0] == depth:
            # The list goes on: its keys join the ones above as parents of what follows.
            paths = parents.get(depth, [])
        else:
            paths = []
        previous = (depth, bool(found))
        if owners is None:
            continue
        for owner in owners:
            if found:
                for name, children in found:
                    full = f"{owner}.{name}" if owner else name
                    keys.setdefault(full, number)
                    for c in children:
                        keys.setdefault(f"{full}.{c}", number)
                    paths.append(full)
            elif owner:
                # Braces in prose, or a line that is only braces: the keys of the key above.
                for inner in BRACE.findall(text):
                    if "," in inner:  # `{name, function}`; `{serial:N}` is a placeholder
                        for c in brace_keys(inner):
                            keys.setdefault(f"{owner}.{c}", number)
        if found:
            parents[depth] = paths
    return keys


def main():
    census, source, kind = sys.argv[1:4]
    page, sections = PAGES[kind]
    read = subprocess.run([census, kind, source], capture_output=True, text=True)
    if read.returncode != 0:
        print(read.stderr)
        raise SystemExit(f"key_census {kind} failed (exit {read.returncode})")
    parser = set(read.stdout.split())
    doc = documented(f"{source}/{page}", sections)
    undocumented = sorted(parser - set(doc))
    unknown = sorted(set(doc) - parser)
    for k in undocumented:
        print(f"{page}: {k}: read by the parser, not documented")
    for k in unknown:
        print(f"{page}:{doc[k]}: {k}: documented, but the parser reads no such key")
    if undocumented or unknown:
        raise SystemExit(1)
    print(f"{page}: the {len(parser)} keys of the {kind} parser, each documented")


if __name__ == "__main__":
    main()
