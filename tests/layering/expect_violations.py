#!/usr/bin/env python3
"""Runs scripts/check-layering on tests/layering/fixture and passes only if it fails with
exactly the two violations the fixture was built to have (one include, one link).

Usage: expect_violations.py CHECKER FIXTURE_ROOT
"""
import re
import subprocess
import sys

EXPECTED = [
    "low/low.h:6: component low includes high/high.h (component high),"
    " which docs/architecture.md does not allow",
    "low/CMakeLists.txt:4: component low links mural_high (component high),"
    " which docs/architecture.md does not allow",
]


def main():
    checker, root = sys.argv[1], sys.argv[2]
    run = subprocess.run([sys.executable, checker, root], capture_output=True, text=True)
    sys.stdout.write(run.stdout + run.stderr)
    # Violation lines are "path:line: ..."; the summary line is not one.
    found = [l for l in run.stdout.splitlines() if re.match(r"\S+:\d+: ", l)]
    if run.returncode != 1:
        print(f"expect_violations: exit status {run.returncode}, expected 1")
        return 1
    if sorted(found) != sorted(EXPECTED):
        print("expect_violations: expected exactly these violations:")
        print("\n".join("  " + e for e in EXPECTED))
        return 1
    print("expect_violations: OK, the checker reported exactly the expected violations")
    return 0


if __name__ == "__main__":
    sys.exit(main())
