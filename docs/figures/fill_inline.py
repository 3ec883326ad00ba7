#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Rewrites the figures inside Markdown prose and tables, <!--f:NAME-->text<!--/f-->, from a figures.json
(figures.py), each file written atomically. An unknown name fails and leaves every file as it was, so a
renamed benchmark entry or metadata key cannot leave a stale number behind. The markers render as nothing.

    python3 docs/figures/fill_inline.py build/figures/figures.json README.md docs/*.md
    python3 docs/figures/fill_inline.py --check docs/*.md    markers well formed; lists the names used
"""
import json
import os
import re
import sys

MARKER = re.compile(r"<!--f:([a-z0-9_.]+)-->(.*?)<!--/f-->")
OPEN = re.compile(r"<!--f:|<!--/f-->")


def markers(path):
    text = open(path).read()
    found = MARKER.findall(text)
    if len(OPEN.findall(text)) != 2 * len(found):
        sys.exit(f"fill_inline: {path} has an unpaired <!--f:NAME--> or <!--/f--> (or one spans lines)")
    for name, value in found:
        if "\n" in value or "<!--" in value:
            sys.exit(f"fill_inline: {path}: the figure {name} holds a line break or another marker")
    return text, found


def main():
    args = sys.argv[1:]
    if args and args[0] == "--check":
        names = sorted({n for p in args[1:] for n, _ in markers(p)[1]})
        print("\n".join(names))
        return
    if len(args) < 2:
        sys.exit(__doc__.strip())
    figures = json.load(open(args[0]))
    new_texts = {}
    for path in args[1:]:
        text, found = markers(path)
        unknown = sorted({n for n, _ in found if n not in figures})
        if unknown:
            sys.exit(f"fill_inline: {path} names figures that {args[0]} does not have: {', '.join(unknown)}")
        new_texts[path] = MARKER.sub(lambda m: f"<!--f:{m[1]}-->{figures[m[1]]}<!--/f-->", text)
    for path, text in new_texts.items():
        with open(path + ".tmp", "w") as f:
            f.write(text)
        os.replace(path + ".tmp", path)


if __name__ == "__main__":
    main()
