#!/usr/bin/env python3
"""Splits a cargo-mutants run (made with -C=--no-fail-fast, docs/testing.md)
into what the tests that predate issue 11 catch and what only its new tests
catch, from each mutant's log:  tests/mutants_split.py MUTANTS_OUT_DIR [-v]"""
import json, re, sys, collections
out = sys.argv[1]
before = {"--lib", "physics", "accuracy", "fmi_inputs", "fmi_errors", "fmi_states"}
o = json.load(open(f"{out}/outcomes.json"))["outcomes"]
counts = collections.Counter()
only_new = []
per_file = collections.defaultdict(collections.Counter)
for x in o:
    s = x["summary"]
    sc = x["scenario"]
    if not isinstance(sc, dict):
        continue  # baseline
    m = sc["Mutant"]
    f = m["file"] if "file" in m else m.get("source_file", "?")
    name = f"{f}:{m['span']['start']['line']}: {m.get('name', '')} {m.get('replacement', '')}"
    if s == "CaughtMutant":
        log = open(f"{out}/{x['log_path']}", errors="replace").read()
        failed = set(re.findall(r"to rerun pass `-p lambda-arm (?:--test (\w+)|(--lib))`", log))
        failed = {a or b for a, b in failed}
        if failed & before:
            counts["caught by the earlier tests"] += 1
            per_file[f]["caught before"] += 1
        else:
            counts["caught only by issue 11's tests"] += 1
            per_file[f]["caught only new"] += 1
            only_new.append((name, sorted(failed)))
    else:
        counts[s] += 1
        per_file[f][s] += 1
print(dict(counts))
for f, c in sorted(per_file.items()):
    print(f, dict(c))
if "-v" in sys.argv:
    for n, fl in only_new:
        print(" ", n, fl)
