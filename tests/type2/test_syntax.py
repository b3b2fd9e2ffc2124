"""Bad type-2 forms: one located error each (line and column of what is wrong), never a
traceback."""

from __future__ import annotations

import pytest

import fuzzydsl
from fuzzydsl.parser import parse

HEAD = "system s {}\ninput x [0, 1] {\n"
TAIL = "\n}\noutput y [0, 1] { a = triangle(0, 0.5, 1) }\nrules { if x is t then y is a }"


@pytest.mark.parametrize("term,col,words", [
    ("  t = triangle(0, 0.5, 1, lower_scale=1.5)", 27, "(0, 1]"),
    ("  t = triangle(0, 0.5, 1, lower_scale=0)", 27, "(0, 1]"),
    ("  t = triangle(0, 0.5, 1, lower_lag=1)", 27, "[0, 1)"),
    ("  t = gaussian(0.5, 0.1, lower_lag=(0.1, 0.2))", 26, "one lower_lag"),
    ("  t = triangle(0, 0.5, 1, lower=triangle(0, 1))", 27, "takes 3"),
    ("  t = triangle(0, 0.5, 1, lower=wobble(0, 1))", 27, "unknown"),
    ("  t = triangle(0, 0.5, 1, lower=triangle(0, 0.5, 1), lower_lag=0.2)", 27, "lower_scale"),
    ("  t = triangle(0, 0.5, 1, lower_scale=0.5, lower_scale=0.6)", 44, "twice"),
    ("  t = triangle(0, 0.5, 1, lower=0.5)", 27, "membership function"),
    ("  t = triangle(0, 0.5, 1, lower_scale=high)", 39, "number"),
])
def test_bad_lower_forms_are_located(term: str, col: int, words: str) -> None:
    with pytest.raises(fuzzydsl.FuzzyError) as err:
        parse(HEAD + term + TAIL)
    span = err.value.span
    assert span is not None and (span.line, span.column) == (3, col), (span, str(err.value))
    assert words in str(err.value)


def test_type_reduction_names_and_aliases() -> None:
    good = HEAD.replace("{}", "{ type_reduction = KarnikMendel }") + \
        "  t = triangle(0, 0.5, 1, lower_scale=0.5)" + TAIL
    assert parse(good).settings.type_reduction == "karnik_mendel"
    with pytest.raises(fuzzydsl.FuzzyError) as err:
        parse(good.replace("KarnikMendel", "karnik"))
    assert err.value.span is not None and err.value.span.line == 1
    assert "karnik_mendel" in str(err.value)  # the hint names it


def test_type2_outputs_need_the_centroid_and_samples() -> None:
    base = HEAD + "  t = triangle(0, 0.5, 1, lower_scale=0.5)" + TAIL
    for change, words in ((("{}", "{ defuzzifier = bisector }"), "centroid"),
                          (("{}", "{ resolution = exact }"), "resolution")):
        with pytest.raises(fuzzydsl.FuzzyError) as err:
            parse(base.replace(*change))
        assert words in str(err.value) and err.value.span is not None


def test_sugeno_terms_take_no_lower_mf() -> None:
    text = ("system s {}\ninput x [0, 1] { t = triangle(0, 0.5, 1) }\n"
            "output y [0, 1] { a = constant(0.5, lower_scale=0.5) }\nrules { if x is t then y is a }")
    with pytest.raises(fuzzydsl.FuzzyError) as err:
        parse(text)
    assert err.value.span is not None and err.value.span.line == 3
