#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Replaces what lies between <!-- NAME:begin --> and <!-- NAME:end --> in a Markdown file with a
file's text (written atomically: the file is whole before and after).

    python3 docs/figures/fill_block.py README.md accuracy build/figures/accuracy.md
"""
import os
import re
import sys


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__.strip())
    target, name, source = sys.argv[1:]
    text = open(source).read().strip()
    doc = open(target).read()
    pattern = rf"(<!-- {re.escape(name)}:begin -->\n)(?:.*?\n)?(<!-- {re.escape(name)}:end -->)"  # the block may be empty
    new, n = re.subn(pattern, lambda m: m.group(1) + text + "\n" + m.group(2), doc, flags=re.S)
    if n != 1:
        sys.exit(f"fill_block: {target} has no (or more than one) <!-- {name}:begin --> ... <!-- {name}:end --> block")
    with open(target + ".tmp", "w") as f:
        f.write(new)
    os.replace(target + ".tmp", target)


if __name__ == "__main__":
    main()
