"""Mutation check of the model's constants: does a 0.05 % change of any one fail a test?

For every number in ``ssp_core/data/constants.py`` and in the tables
``ssp_core/data/*.json``, one at a time: copy the project to a temporary directory, multiply
that one number by 1.0005 there (a textual edit of constants.py; the JSON table re-written
with the one value changed), run the worked-example tests (and the targeted tests of the
constants they cannot reach) against the copy, and record the first failing test. Prints
a Markdown table; ``--write FILE`` also writes it, with the list of numbers skipped and why.

    nice -n 10 .venv/bin/python scripts/mutate_constants.py --write docs/mutation.md

Numbers skipped: the bounds of input validation (they decide whether a request is
accepted, not what an accepted one computes) and zeros (scaling leaves them as they
are). Everything else is mutated, so a constant that no test sees shows up as NOT CAUGHT.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import tokenize
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
DATA = Path("ssp_core") / "data"
FACTOR = 1.0005
TESTS = ("tests/test_worked_examples.py", "tests/test_model_constants.py")
COPIED = ("ssp_core", "app", "tests", "pyproject.toml")

# constants.py names that bound the input (the "hard limits" of a request, docs/model.md §3):
# a request inside them is computed the same whatever they are.
VALIDATION_BOUNDS = {
    "PERCENTILE_RANGE": "validation bound of subject.percentile (§2)",
    "STATURE_RANGE_M": "validation bound of subject.stature_m (§2)",
    "MASS_RANGE_KG": "validation bound of subject.mass_kg (§2)",
    "TRUNK_FLEXION_RANGE_DEG": "validation bound of a posture angle (§3)",
    "LATERAL_BEND_RANGE_DEG": "validation bound of a posture angle (§3)",
    "AXIAL_ROTATION_RANGE_DEG": "validation bound of a posture angle (§3)",
    "ARM_VERTICAL_RANGE_DEG": "validation bound of a posture angle (§3)",
    "ARM_HORIZONTAL_RANGE_DEG": "validation bound of a posture angle (§3)",
    "LEG_RANGE_DEG": "validation bound of a posture angle (§3)",
    "HAND_LOAD_MAX_N": "validation bound of a hand load (§3)",
    "HAND_LOAD_VERTICAL_RANGE_DEG": "validation bound of a hand load (§3)",
    "HAND_LOAD_HORIZONTAL_RANGE_DEG": "validation bound of a hand load (§3)",
    "TRUNK_DEPTH_RANGE_M": "validation bound of options.trunk (§7)",
    "TRUNK_WIDTH_RANGE_M": "validation bound of options.trunk (§7)",
    "INTENSITY_CAP_RANGE_N_PER_CM2": "validation bound of options.intensity_cap_n_per_cm2 (§7)",
    "L4L5_FORCE_LIMIT_N": "validation bound of POST /v1/lowback/l4l5's load",
    "L4L5_MOMENT_LIMIT_NM": "validation bound of POST /v1/lowback/l4l5's load",
    "CUSTOM_LIMIT_MAX_N": "validation bound of custom options.limits (§8)",
}

# Constants that no test can catch at 0.05 %, and why (shown beside NOT CAUGHT).
UNCATCHABLE = {
    "DEG": "referenced nowhere in ssp_core, app or bench (angles go through numpy's "
    "radians/degrees): dead, can go",
    "DOUBLE_LP_SLACK": "moves the double LP's bound sigma* + 1e-6 max(sigma*, 1) by 5e-10 "
    "relative: far under the solvers' own tolerance (1e-8)",
    "UNIQUENESS_SLACK": "moves the uniqueness band C* + 1e-6 max(|C*|, BW) by 5e-10 BW "
    "(under 1 uN): far under the solvers' own tolerance",
    "STANDALONE_BODY_WEIGHT_N": "only the stand-alone L4/L5 endpoint's uniqueness band "
    "(1e-6 x 1000 N = 1 mN) reads it; 0.05 % of that is 0.5 uN",
    "ZERO_FORCE_N": "a muscle force is reported as 0 under 1e-9 N: only a force between "
    "1e-9 and 1.0005e-9 N would show the change",
}


@dataclass(frozen=True)
class Mutation:
    label: str  # the constant, as a reader finds it in its file
    file: str  # relative to the project root
    apply: Any  # (project copy: Path) -> None


@dataclass(frozen=True)
class Skipped:
    label: str
    file: str
    reason: str


def _scaled(text: str) -> str:
    return repr(float(text.replace("_", "")) * FACTOR)


def constants_py() -> Iterator[Mutation | Skipped]:
    """Each number literal of constants.py (each element of a tuple, each factor of a
    product), named by the constant it is part of."""
    rel = str(DATA / "constants.py")
    source = (ROOT / rel).read_text(encoding="utf-8")
    lines = source.splitlines(keepends=True)
    offsets = [0]
    for line in lines:
        offsets.append(offsets[-1] + len(line))
    name, depth, part = None, 0, 0
    before: list[str] = ["", ""]  # the two tokens before this one
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        sign = "-" if before[1] == "-" and before[0] in ("=", "(", ",") else ""
        before = [before[1], tok.string]
        if tok.type == tokenize.NAME and depth == 0 and tok.start[1] == 0:
            name, part = tok.string, 0
        elif tok.type == tokenize.OP and tok.string in "([{":
            depth += 1
        elif tok.type == tokenize.OP and tok.string in ")]}":
            depth -= 1
        elif tok.type == tokenize.OP and tok.string == "," and depth == 1:
            part += 1
        elif tok.type == tokenize.NUMBER and name is not None and name.isupper():
            index = f"[{part}]" if depth else ""
            label = f"{name}{index} ({sign}{tok.string})"
            if name in VALIDATION_BOUNDS:
                yield Skipped(label, rel, VALIDATION_BOUNDS[name])
                continue
            start = offsets[tok.start[0] - 1] + tok.start[1]
            end = offsets[tok.end[0] - 1] + tok.end[1]
            new = source[:start] + _scaled(tok.string) + source[end:]

            def apply(copy: Path, new: str = new) -> None:
                (copy / rel).write_text(new, encoding="utf-8")

            yield Mutation(label, rel, apply)


def _numbers(x: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[tuple[Any, ...], float]]:
    if isinstance(x, dict):
        for k, v in x.items():
            yield from _numbers(v, (*path, k))
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from _numbers(v, (*path, i))
    elif isinstance(x, int | float) and not isinstance(x, bool):
        yield path, x


def _dotted(path: tuple[Any, ...]) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else f".{p}" if out else p
    return out


def json_tables() -> Iterator[Mutation | Skipped]:
    """Each number of each JSON table."""
    for file in sorted((ROOT / DATA).glob("*.json")):
        rel = str(DATA / file.name)
        table = json.loads(file.read_text(encoding="utf-8"))
        for path, value in _numbers(table):
            label = f"{_dotted(path)} ({value!r})"
            if value == 0:
                yield Skipped(label, rel, "0: scaling leaves it unchanged")
                continue

            def apply(copy: Path, rel: str = rel, path: tuple[Any, ...] = path) -> None:
                data = json.loads((copy / rel).read_text(encoding="utf-8"))
                node = data
                for p in path[:-1]:
                    node = node[p]
                node[path[-1]] = node[path[-1]] * FACTOR
                (copy / rel).write_text(json.dumps(data, indent=2), encoding="utf-8")

            yield Mutation(label, rel, apply)


def _copy_project(dest: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis")
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=ignore)
        else:
            shutil.copy2(src, dest / name)


def _env(copy: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(copy), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def run_tests(copy: Path, tests: tuple[str, ...]) -> tuple[int, str]:
    """(pytest's exit code, the first failing test's id or the output's tail)."""
    cmd = [sys.executable, "-m", "pytest", *tests, "-x", "-q", "-p", "no:cacheprovider"]
    proc = subprocess.run(cmd, cwd=copy, env=_env(copy), capture_output=True, text=True)
    out = proc.stdout + proc.stderr
    for line in out.splitlines():
        if line.startswith(("FAILED ", "ERROR ")):
            return proc.returncode, line.split(" ", 1)[1].split(" - ", 1)[0]
    return proc.returncode, out.strip().splitlines()[-1] if out.strip() else ""


def check_copy_is_imported(copy: Path) -> None:
    code = "import ssp_core, app; print(ssp_core.__file__); print(app.__file__)"
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=copy, env=_env(copy), capture_output=True, text=True
    ).stdout.split()
    assert out and all(Path(p).is_relative_to(copy) for p in out), out


def table(rows: list[tuple[str, str, str]]) -> str:
    lines = ["| constant | file | caught by (first failing test) |", "|---|---|---|"]
    lines += [f"| `{c}` | `{f}` | {by} |" for c, f, by in rows]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", type=Path, help="also write the report (Markdown) here")
    ap.add_argument("--only", help="mutate only the constants whose label contains this")
    ap.add_argument("--tests", nargs="+", default=list(TESTS), help="test files to run")
    args = ap.parse_args()
    tests = tuple(args.tests)

    items = [*constants_py(), *json_tables()]
    mutations = [m for m in items if isinstance(m, Mutation)]
    skipped = [s for s in items if isinstance(s, Skipped)]
    if args.only:
        mutations = [m for m in mutations if args.only in m.label]

    with tempfile.TemporaryDirectory(prefix="ssp-mutate-") as tmp:
        base = Path(tmp) / "base"
        _copy_project(base)
        check_copy_is_imported(base)
        code, detail = run_tests(base, tests)
        if code != 0:
            print(f"the unmutated copy fails ({detail}): fix that first", file=sys.stderr)
            return 1
        rows: list[tuple[str, str, str]] = []
        started = time.monotonic()
        for k, m in enumerate(mutations, 1):
            copy = Path(tmp) / f"m{k}"
            shutil.copytree(base, copy)
            m.apply(copy)
            code, detail = run_tests(copy, tests)
            if code == 0:
                name = m.label.split(" ", 1)[0]
                why = UNCATCHABLE.get(name)
                caught = "**NOT CAUGHT**" + (f": {why}" if why else "")
            elif code == 1:
                caught = f"`{detail}`"
            else:  # the copy did not even run its tests
                caught = f"error (pytest exit {code}: {detail})"
            rows.append((m.label, m.file, caught))
            shutil.rmtree(copy)
            elapsed = time.monotonic() - started
            print(f"[{k}/{len(mutations)} {elapsed:.0f} s] {m.label}: {caught}", file=sys.stderr)

    report = table(rows)
    print(report)
    missed = sum(r[2].startswith("**NOT CAUGHT**") for r in rows)
    print(f"\n{len(rows)} mutated, {len(rows) - missed} caught, {missed} not caught")
    if args.write:
        skip_lines = "\n".join(f"| `{s.label}` | `{s.file}` | {s.reason} |" for s in skipped)
        args.write.write_text(
            "# Mutation check of the model's constants\n\n"
            f"Each number of `ssp_core/data/constants.py` and `ssp_core/data/*.json` multiplied "
            f"by {FACTOR} alone in a copy of the project, then `pytest {' '.join(tests)} -x -q` "
            "run against that copy (`scripts/mutate_constants.py --write docs/mutation.md`). "
            "The first failing test is listed. A constant caught in "
            "`tests/test_worked_examples.py` changes a value of a worked example by more "
            "than 1e-5; one caught only in `tests/test_model_constants.py` reaches no worked "
            "example (a threshold no example comes near, a clamp none reaches, a population "
            "value of percentiles none uses, a muscle parameter whose effect the examples' "
            "symmetric postures cancel), so it is checked there by its effect, computed from "
            "docs/model.md.\n\n"
            f"{report}\n\n{len(rows)} mutated, {len(rows) - missed} caught, "
            f"{missed} not caught.\n\n## Not mutated\n\n"
            "| constant | file | why |\n|---|---|---|\n"
            f"{skip_lines}\n",
            encoding="utf-8",
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
