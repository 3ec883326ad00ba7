#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The docs' generated figures (docs/figures/fill_inline.py, figures.py): the filler on files of its own, then
README.md and docs/*.md themselves: every <!--f:NAME--> marker well formed, and every figure drawn from a file in
the repository (the shipped capture model's metadata, the recorded benchmark run) equal to what that file says now,
so that new weights or a new recorded run without `bash docs/make_figures.sh` fail here.

    python3 tests/docs_figures_test.py SOURCE_DIR WORK_DIR
"""
import glob
import json
import os
import subprocess
import sys

SOURCE, WORK = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(SOURCE, "docs", "figures"))
import figures  # noqa: E402
import fill_inline  # noqa: E402

FILL = [sys.executable, os.path.join(SOURCE, "docs", "figures", "fill_inline.py")]
# Names measured by make_figures.sh itself (captures, vmp eval, the tests it runs): checked there, not here.
MEASURED = ("walk.", "squats.", "prior.", "prior_fit0.", "agreement.", "tracker.", "rectify_walk.", "live.")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def run(*args):
    return subprocess.run(FILL + list(args), capture_output=True, text=True)


def filler_on_its_own_files():
    os.makedirs(WORK, exist_ok=True)
    fig = os.path.join(WORK, "figures.json")
    json.dump({"a.b": "1.5", "c": "2 ms"}, open(fig, "w"))
    doc = os.path.join(WORK, "doc.md")
    open(doc, "w").write("x <!--f:a.b-->9.9<!--/f--> mm, | <!--f:c-->old<!--/f--> |\n<!--f:a.b--><!--/f-->\n")
    r = run(fig, doc)
    check(r.returncode == 0, f"fill_inline failed on a good file: {r.stderr}")
    check(open(doc).read() == "x <!--f:a.b-->1.5<!--/f--> mm, | <!--f:c-->2 ms<!--/f--> |\n<!--f:a.b-->1.5<!--/f-->\n",
          "fill_inline did not replace every marker's text")
    other = os.path.join(WORK, "other.md")
    open(other, "w").write("<!--f:a.b-->0<!--/f-->\n")
    bad = os.path.join(WORK, "bad.md")
    open(bad, "w").write("<!--f:missing-->3<!--/f-->\n")
    r = run(fig, other, bad)
    check(r.returncode != 0 and "missing" in r.stderr, "an unknown name did not fail with its name")
    check(open(other).read() == "<!--f:a.b-->0<!--/f-->\n", "a failed run wrote one of its files")
    for text in ("<!--f:a.b-->1\n2<!--/f-->\n", "<!--f:a.b-->1\n", "1<!--/f-->\n",
                 "<!--f:a.b-->1<!--f:c-->2<!--/f-->\n"):
        open(bad, "w").write(text)
        r = run(fig, bad)
        check(r.returncode != 0 and open(bad).read() == text, f"a broken marker was not refused: {text!r}")
    check(not glob.glob(os.path.join(WORK, "*.tmp")), "fill_inline left a .tmp file")


def docs_are_current():
    docs = [os.path.join(SOURCE, "README.md")] + sorted(glob.glob(os.path.join(SOURCE, "docs", "*.md")))
    known = figures.capture_figures(os.path.join(SOURCE, "vmp", "data", "capture"))
    known.update(figures.bench_figures(os.path.join(SOURCE, "docs", "bench", "vmp_bench.json")))
    used = 0
    for path in docs:
        _, found = fill_inline.markers(path)
        for name, value in found:
            used += 1
            rel = os.path.relpath(path, SOURCE)
            if name.startswith(MEASURED):
                check(value != "", f"{rel}: the figure {name} is empty")
            elif name not in known:
                check(False, f"{rel}: the figure {name} is not in the shipped metadata or the recorded run")
            else:
                check(value == known[name], f"{rel}: {name} reads {value!r}, the repository says {known[name]!r} "
                      "(run bash docs/make_figures.sh)")
    check(used > 0, "no <!--f:NAME--> figure in README.md or docs/")


filler_on_its_own_files()
docs_are_current()
for f in failures:
    print("FAIL:", f)
print(f"docs_figures: {'ok' if not failures else f'{len(failures)} failures'}")
sys.exit(1 if failures else 0)
