"""A Pygments lexer for ``.fz`` files: ``pygmentize -l fz rules/fuzzy_pi.fz``.

Registered through the ``pygments.lexers`` entry point (see pyproject.toml). Without the package
installed: ``pygmentize -l fuzzydsl/highlight.py:FzLexer -x rules/fuzzy_pi.fz``.

It follows ``grammar.lark``: keywords are case-insensitive, names are not; a membership shape or
``partition`` before ``(`` is a builtin; the word after ``input``/``output`` is the variable being
declared, the names before ``=`` in a variable block are the terms being defined; hedges (``very``,
``somewhat``, ...) after ``is`` are pseudo-keywords; ``-`` in a table cell is "no rule here".
Only this module imports Pygments; the rest of fuzzydsl does not need it.
"""

from __future__ import annotations

try:
    from pygments.lexer import RegexLexer, bygroups, include, words
    from pygments.token import (Comment, Keyword, Name, Number, Operator, Punctuation, String,
                                Whitespace, _TokenType)
except ImportError as exc:  # say which extra brings it, instead of a bare ModuleNotFoundError
    from .extras import missing_message

    raise ImportError(missing_message("pygments", "fuzzydsl.highlight")) from exc

__all__ = ["FzLexer"]


def _groups(*types: _TokenType) -> object:
    """Pygments' ``bygroups`` (one token type per regex group), typed: types-Pygments leaves it
    unannotated, so the one call is excused here instead of at every rule."""
    return bygroups(*types)  # type: ignore[no-untyped-call]

_SHAPES = ("triangle", "trapezoid", "rectangle", "ramp", "gaussian", "gaussian2", "bell",
           "sigmoid", "sigmoid_difference", "sigmoid_product", "s_shape", "z_shape", "pi_shape",
           "cosine", "spike", "singleton", "points", "constant", "linear", "partition",
           "arc", "binary", "concave", "semi_ellipse", "function")
_HEDGES = ("very", "somewhat", "extremely", "seldom", "any")
_OPERATORS = ("min", "max", "prod", "product", "probor", "sum", "centroid", "bisector", "mom",
              "som", "lom", "weighted_average", "weighted_sum", "clamp", "error", "exact",
              "bounded_difference", "drastic_product", "einstein_product", "hamacher_product",
              "nilpotent_minimum", "bounded_sum", "drastic_sum", "einstein_sum", "hamacher_sum",
              "nilpotent_maximum", "true", "false", "normalized_sum", "linspace", "midpoint",
              # rule blocks' activation methods (fuzzylite's)
              "general", "first", "last", "highest", "lowest", "proportional", "threshold",
              "karnik_mendel", "ekm", "iasc", "eiasc")  # type_reduction (interval type-2)
_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"


class FzLexer(RegexLexer):
    """Lexer for fuzzydsl rule bases (``.fz``)."""

    name = "fuzzydsl"
    aliases = ["fz", "fuzzydsl"]
    filenames = ["*.fz"]
    mimetypes = ["text/x-fz"]
    url = "https://example.invalid/fuzzydsl"  # the project has no public home page yet
    version_added = ""

    tokens = {
        "common": [
            (r"[ \t\f\r\n]+", Whitespace),
            (r"#[^\n]*", Comment.Single),
            (r'"(?:[^"\\\n]|\\.)*"', String.Double),
        ],
        "root": [
            include("common"),
            (r"(?i)(system)(\s+)(" + _NAME + ")", _groups(Keyword.Declaration, Whitespace,
                                                          Name.Class)),
            (r"(?i)(input|output)(\s+)(" + _NAME + ")", _groups(Keyword.Declaration, Whitespace,
                                                                Name.Variable)),
            (r'(?i)(unit)(\s+)("(?:[^"\\\n]|\\.)*")', _groups(Keyword, Whitespace, String.Double)),
            (r"(?i)(unit)(\s+)([A-Za-z%°µ][A-Za-z0-9%°µ/^*.·-]*)", _groups(Keyword, Whitespace,
                                                                             Name.Constant)),
            (r"(?i)(rules|table)\b", Keyword.Declaration),
            # chains (fuzzydsl.chain): import "f.fz" as name, chain name { a.y -> b.x }
            (r'(?i)(import)(\s+)("(?:[^"\\\n]|\\.)*")(\s+)(as)(\s+)(' + _NAME + ")",
             _groups(Keyword.Namespace, Whitespace, String.Double, Whitespace, Keyword.Namespace,
                     Whitespace, Name.Class)),
            (r"(?i)(chain)(\s+)(" + _NAME + ")", _groups(Keyword.Declaration, Whitespace,
                                                         Name.Class)),
            (r"(" + _NAME + r")(\.)(" + _NAME + ")", _groups(Name.Class, Punctuation, Name)),
            (r"(?i)(if|then|when|default|weight|with)\b", Keyword),
            (r"(?i)(is)(\s+)((?:(?:not|very|somewhat|extremely|seldom|any)\s+)*)",
             _groups(Operator.Word, Whitespace, Keyword.Pseudo)),
            (r"(?i)(and|or|not)\b", Operator.Word),
            (words(_SHAPES, suffix=r"(?=\s*\()"), Name.Builtin),
            (words(_OPERATORS, suffix=r"\b"), Name.Constant),
            # the term names being defined (several before partition), or a setting's key
            (r"((?:" + _NAME + r"[ \t]+)*" + _NAME + r")([ \t]*)(=)",
             _groups(Name.Attribute, Whitespace, Operator)),
            (_NAME, Name),
            (_NUMBER, Number),
            (r"->|\\|/|=", Operator),
            (r"\*\*|[+*%^]", Operator),  # a function term's formula
            (r"-", Punctuation),  # a '-' table cell: no rule here, on purpose
            (r"[{}\[\](),]", Punctuation),
        ],
    }
