"""The seeded short run of the .fz text fuzzer (tests/fuzz/text_fuzz.py), and its oracle's own
tests: the oracle must notice a misplaced caret, a wrong line:col and a traceback, or a clean
run would prove nothing."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from fuzzydsl.errors import FuzzySyntaxError, Span  # noqa: E402
from tests.fuzz import text_fuzz as tf  # noqa: E402

COUNT = 1500  # ~25 s of CPU here; the long run is python -m tests.fuzz.text_fuzz


def test_a_seeded_run_has_no_failures(tmp_path: Path) -> None:
    rep = tf.fuzz(seed=20261215, count=COUNT, deep_every=25)
    assert rep.texts == COUNT
    assert rep.loaded > COUNT // 10, rep.summary()  # enough texts reach fmt, eval and compile
    assert set(rep.by_kind) == {"generated", "line-ends", "mutated-seed", "mutated-generated",
                                "deep", "soup"}
    if rep.failures:
        tf.write_failures(rep, tmp_path, per_kind=1)
        shown = "\n".join(p.read_text(encoding="utf-8") for p in sorted(tmp_path.glob("*.txt")))
        pytest.fail(f"{rep.summary()}\n{shown}")


TEXT = "system s { }\r\ninput x [0, 1] { lo = triangle(0, 0, 1) }\r\nrules { if x is lo }\r\n"


BRACE = TEXT.index("}", TEXT.index("rules"))


def _error(span: Span) -> FuzzySyntaxError:
    return FuzzySyntaxError("boom", span, path="fuzz.fz", text=TEXT)


def test_the_oracle_accepts_a_true_location() -> None:
    tf.check_error(_error(Span(3, 20, 3, 21, BRACE, BRACE + 1)), TEXT, "t")


@pytest.mark.parametrize("span", [Span(3, 21, 3, 22, BRACE, BRACE + 1),  # offset elsewhere
                                  Span(3, 22, 3, 23, 0, 0),  # past the end of the line
                                  Span(4, 1, 4, 2, 0, 0),  # past the last line
                                  Span(2, 1, 2, 2, 3, 4)])
def test_the_oracle_rejects_a_false_location(span: Span) -> None:
    with pytest.raises(tf.Disagreement):
        tf.check_error(_error(span), TEXT, "t")


def test_the_oracle_rejects_a_misplaced_caret(monkeypatch: pytest.MonkeyPatch) -> None:
    err = _error(Span(3, 20, 3, 21, 0, 0))
    monkeypatch.setattr(type(err), "render", lambda self: "fuzz.fz:3:20: boom\n    x\n     ^")
    with pytest.raises(tf.Disagreement):
        tf.check_error(err, TEXT, "t")


def test_a_crash_is_a_failure_with_its_stage(monkeypatch: pytest.MonkeyPatch) -> None:
    import fuzzydsl.loading

    def crash(*args, **kwargs):
        raise IndexError("list index out of range")

    monkeypatch.setattr(fuzzydsl.loading, "loads", crash)
    out = tf.run_text("system s { }")
    assert (out.stage, out.error) == ("load", "IndexError")


def test_shrinking_keeps_the_failure() -> None:
    text = ("system s { }\ninput x [0, 1] { lo = triangle(0, 0, 1) }\n"
            "output y [0, 1] { a = triangle(0, 0, 1) }\nrules { if x is lo then y is a }\n")
    failure = tf.Outcome("load", "IndexError")
    import fuzzydsl.loading as loading

    real = loading.loads

    def picky(text: str, *args, **kwargs):
        if "lo" in text and "then" in text:
            raise IndexError("boom")
        return real(text, *args, **kwargs)

    loading.loads = picky
    try:
        small = tf.shrink(text, failure)
    finally:
        loading.loads = real
    assert "lo" in small and "then" in small and len(small) < len(text) // 3
