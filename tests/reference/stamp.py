#!/usr/bin/env python3
"""The stamp of the reference data: which generator and which pinned versions made
tests/data/*.npy, and what those files hold.

    python -m tests.reference.stamp check    exit 0 if tests/data is current, 1 (and why) if not
    python -m tests.reference.stamp write    record the current state (make_core_reference
                                             does this after writing the data)

`tests/data/reference.stamp` (committed with the data) holds the SHA-256 of every input of
the generator (its scripts in tests/reference/ and the pinned versions in
tests/requirements.txt and tests/constraints.txt) and of every data file. The data is
current when both sets match: a changed generator or pin, or a data file edited or left
behind, makes `check` fail, so the test run regenerates it (tests/run_all.sh) or CI fails.
"""

from __future__ import annotations

import hashlib
import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
STAMP = DATA / "reference.stamp"
# Everything the data is a function of: the generator, the modules it imports from
# tests/reference/, and the pinned Python packages.
INPUTS = [
    "tests/reference/make_core_reference.py",
    "tests/reference/closed_loop_reference.py",
    "tests/reference/placement_reference.py",
    "tests/reference/puma_pin.py",
    "tests/reference/pin_plant.py",
    "tests/requirements.txt",
    "tests/constraints.txt",
]


def _sha(path: pathlib.Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def current() -> dict:
    """The stamp the files on disk have now."""
    return {
        "inputs": {p: _sha(ROOT / p) for p in INPUTS},
        "outputs": {p.name: _sha(p) for p in sorted(DATA.glob("*.npy"))},
    }


def problems() -> list[str]:
    """Why tests/data is not current (empty if it is)."""
    if not STAMP.exists():
        return [f"{STAMP.relative_to(ROOT)} is missing"]
    want = json.loads(STAMP.read_text())
    have = current()
    out = []
    for kind, what in (("inputs", "changed since the data was made"), ("outputs", "differs from the stamp")):
        for name in sorted(set(want.get(kind, {})) | set(have[kind])):
            a, b = want.get(kind, {}).get(name), have[kind].get(name)
            if a != b:
                state = "is new" if a is None else "is gone" if b is None else what
                out.append(f"{kind[:-1]} {name} {state}")
    return out


def write() -> None:
    STAMP.write_text(json.dumps(current(), indent=1, sort_keys=True) + "\n")


def main(argv: list[str]) -> int:
    if argv[1:] == ["write"]:
        write()
        return 0
    if argv[1:] == ["check"]:
        found = problems()
        for p in found:
            print(f"reference data is stale: {p}", file=sys.stderr)
        return 1 if found else 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
