#!/usr/bin/python3
"""Check that every Catch test case of dfcouple_tests runs under some ctest entry.

The ctest entries that run dfcouple_tests (dfcouple_add_catch() in
cmake/dfcoupleTesting.cmake) each select test cases with a Catch test spec; a
test case that no spec selects would never run. This script asks the
executable itself which test cases exist (`--list-test-names-only`, hidden ones
included) and which ones each entry's spec selects, with the same spec
argument ctest passes, and fails naming every test case that no entry selects
(with its file and line) and every entry that selects nothing.

Usage: /usr/bin/python3 tests/check_registration.py <dfcouple_tests> <entries file>
The entries file (written at configure time) has one line per ctest entry:
<ctest name> TAB <catch test spec>. Exit 0 when every test case is covered.
"""
import subprocess
import sys

# Catch's spec for "every test case": a name pattern selects hidden test cases too.
ALL_TESTS = "*"


def listed(exe, spec):
    """The names of the test cases `spec` selects, each with its "file:line"."""
    p = subprocess.run([exe, spec, "--list-test-names-only", "--verbosity", "high"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Catch 2 exits with the number of listed test cases; only a crash is an error.
    if p.returncode < 0 or p.stderr.strip():
        sys.exit(f"check_registration: '{exe} {spec} --list-test-names-only' failed "
                 f"(exit {p.returncode}): {p.stderr.strip()}")
    cases = {}
    for line in p.stdout.splitlines():
        if not line.strip():
            continue
        name, _, where = line.rpartition("\t@")
        if not name:  # no location: an older Catch or another verbosity
            name, where = line, "?"
        if name.startswith('"') and name.endswith('"'):  # Catch quotes names that start with '#'
            name = name[1:-1]
        cases[name] = where
    return cases


def where_key(where):
    """Sorts "file:line" by file, then by line number."""
    file, _, line = where.rpartition(":")
    return (file, int(line)) if line.isdigit() else (where, 0)


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    exe, entries_file = argv[1], argv[2]
    entries = []
    with open(entries_file, encoding="utf-8") as f:
        for line in f:
            line = line.rstrip("\n")
            if line:
                name, _, spec = line.partition("\t")
                entries.append((name, spec))

    every = listed(exe, ALL_TESTS)
    covered = {}  # test case -> the ctest entries that run it
    empty = []
    for name, spec in entries:
        selected = listed(exe, spec)
        if not selected:
            empty.append(f"{name} (spec \"{spec}\")")
        for case in selected:
            covered.setdefault(case, []).append(name)

    missing = sorted(set(every) - set(covered), key=lambda c: where_key(every[c]))
    twice = sorted(c for c, names in covered.items() if len(names) > 1)
    print(f"check_registration: {len(every)} test cases, {len(entries)} ctest entries "
          f"run dfcouple_tests, {len(every) - len(missing)} test cases covered")
    for case in twice:  # allowed (e.g. one case under two environments), but it costs time
        print(f"  note: run by {len(covered[case])} entries ({', '.join(covered[case])}): {case}")
    if empty:
        print(f"check_registration: {len(empty)} ctest entries select no test case:")
        for e in empty:
            print(f"  {e}")
    if missing:
        print(f"check_registration: {len(missing)} test cases run under no ctest entry "
              "(give them tags that an entry of tests/*.cmake selects, or add an entry):")
        for case in missing:
            print(f"  {every[case]}: {case}")
    return 1 if missing or empty else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
