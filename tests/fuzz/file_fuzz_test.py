"""The mutated-file fuzzer, seeded and short: 2,000 damaged .fis/.fcl/.fll/.npz files (500 per
format), none may end in anything but a located error or a system that prints and reads back.
The long run is ``python tests/fuzz/file_fuzz.py --count 100000 --seed 1 --out DIR``.

The oracle itself is tested too: on a reader that crashes, on an error whose caret points past
its line, on an error for another file, it must report a failure.
"""

from __future__ import annotations

import random
import sys
import warnings
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import file_check  # noqa: E402
import file_fuzz  # noqa: E402
import file_mutate  # noqa: E402

from fuzzydsl.errors import FuzzySyntaxError, Span  # noqa: E402

SEED, COUNT = 20261215, 2000


def test_seeded_mutated_files(tmp_path: Path) -> None:
    failures = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # extreme numbers overflow in numpy
        for i in range(COUNT):
            fmt, name, data, cli = file_fuzz.case(SEED, i)
            failure = file_fuzz.run_one(fmt, data, tmp_path, cli)
            if failure is not None:
                failures.append((i, name, failure))
    summary = "\n".join(f"case {i} ({name}): {' | '.join(f.signature)}\n{f.detail[-800:]}"
                        for i, name, f in failures[:5])
    assert not failures, f"{len(failures)} of {COUNT} failed; re-run one with python " \
                         f"tests/fuzz/file_fuzz.py --seed {SEED} --case N\n{summary}"


def test_cases_are_reproducible_and_varied() -> None:
    a = [file_fuzz.case(SEED, i) for i in range(40)]
    assert a == [file_fuzz.case(SEED, i) for i in range(40)]
    assert len({data for _, _, data, _ in a}) == 40
    assert {fmt for fmt, *_ in a} == {"fis", "fcl", "fll", "npz"}


def test_the_oracle_reports_a_crashing_reader(tmp_path: Path, monkeypatch) -> None:
    from fuzzydsl.interop import fis

    def crash(text: str, path: str | None = None):
        raise OverflowError("cannot convert float infinity to integer")

    monkeypatch.setattr(fis, "loads", crash)
    data = (Path(__file__).parents[1] / "interop" / "fixtures" / "heater.fis").read_bytes()
    failure = file_check.check_text("fis", tmp_path / "x.fis", data)
    assert failure is not None and failure.signature[:3] == ("fis", "import", "OverflowError")


@pytest.mark.parametrize("span, path, problem", [
    (Span(1, 9, 1, 10), "x.fis", "column"),  # past the end of 'abc'
    (Span(3, 1, 3, 2), "x.fis", "line"),  # the text has 2 lines
    (Span(1, 1, 1, 2), "other.fis", "path"),
])
def test_the_oracle_reports_misplaced_errors(span: Span, path: str, problem: str) -> None:
    text = "abc\ndef\n"
    err = FuzzySyntaxError("bad", span, path=path, text=text)
    found = file_check.located_problem(err, "x.fis", text)
    assert found is not None and found.startswith(problem), found
    good = FuzzySyntaxError("bad", Span(2, 2, 2, 3), path="x.fis", text=text)
    assert file_check.located_problem(good, "x.fis", text) is None


def test_mutators_keep_to_their_kind() -> None:
    rng = random.Random(5)
    data = b"[System]\nName='a'\nRange=[0 1]\n"
    for mutate in file_mutate.TEXT_MUTATORS:
        out = mutate(rng, data)
        assert isinstance(out, bytes)
    out = file_mutate.replace_number(random.Random(2), data)
    assert out != data and any(x.encode() in out for x in file_mutate.EXTREMES if x)
