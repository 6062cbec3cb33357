#!/usr/bin/env python3
"""Prints what chosen tests printed (their figures), from ctest's LastTest.log.

    print_test_output.py LAST_TEST_LOG NAME_REGEX

ctest --output-on-failure shows a passing test's output only in its log; the tests whose figures
a reader of the CI log wants (round trips, recovery times, the cost of security) are printed here
whether they passed or not, without their PASS lines (the tally stays). Prints nothing, and exits
0, when the log is missing or no test matches.
"""
import re
import sys


def main():
    path, pattern = sys.argv[1], re.compile(sys.argv[2])
    try:
        text = open(path, encoding="utf-8", errors="replace").read()
    except OSError:
        return 0
    # Each test: "N/M Testing: NAME" ... "Output:" / dashes ... "<end of output>" ... "Test Passed."
    sections = re.finditer(r"^\d+/\d+ Testing: (\S+)\n(.*?)^<end of output>\n(.*?)^Test (?!time)([\w ]+?)\.?$",
                           text, re.S | re.M)
    for m in sections:
        name, body, tail, verdict = m.group(1), m.group(2), m.group(3), m.group(4)
        if not pattern.search(name):
            continue
        output = body.split("Output:\n", 1)[-1].split("\n", 1)[-1]  # after the dashes under "Output:"
        took = re.search(r"Test time = +([0-9.]+) sec", tail)
        print(f"==== {name}: {verdict.lower()}" + (f", {took.group(1)} s" if took else ""))
        for line in output.splitlines():
            if not line.startswith("PASS "):
                print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
