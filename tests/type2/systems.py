"""Random interval type-2 systems as .fz text (Mamdani and Sugeno), for the differential tests."""

from __future__ import annotations

import numpy as np

from fuzzydsl.printer import number


def _term(rng: np.random.Generator, name: str, lo: float, hi: float, matlab: bool = False) -> str:
    w = hi - lo
    kind = rng.choice(["triangle", "trapezoid", "gaussian"])
    if kind == "gaussian":
        params = [lo + w * rng.uniform(), w * rng.uniform(0.05, 0.4)]
    else:
        k = 3 if kind == "triangle" else 4
        params = sorted(lo - 0.1 * w + 1.2 * w * rng.uniform(size=k))
    args = ", ".join(number(float(round(p, 4))) for p in params)
    style = rng.integers(0, 4)
    extra = ""
    scale = number(float(round(rng.uniform(0.3, 1.0), 3)))
    lag = number(float(round(rng.uniform(0.0, 0.6), 3)))
    if style == 1:
        extra = f", lower_scale={scale}, lower_lag={lag}"
    elif style == 2 and kind != "gaussian":
        lag2 = number(float(round(rng.uniform(0.0, 0.6), 3)))
        extra = f", lower_lag=({lag}, {lag2}), lower_scale={scale}"
    elif style == 3 and kind == "triangle" and not matlab:
        a, b, c = (float(round(p, 4)) for p in params)
        inner = f"{number(a + (b - a) * 0.3)}, {number(b)}, {number(c - (c - b) * 0.3)}"
        extra = f", lower=triangle({inner}), lower_scale={scale}"
    elif style == 3:
        extra = f", lower_scale={scale}"
    return f"{name} = {kind}({args}{extra})"


def random_system(rng: np.random.Generator, matlab: bool = False) -> str:
    """A random system; ``matlab``: only what a type-2 .fis holds exactly (101 samples, no
    defaults, no hedges or negated groups, no explicit lower shapes)."""
    n_in = int(rng.integers(1, 4))
    sugeno = bool(rng.uniform() < 0.3)
    tnorm = rng.choice(["min", "prod"])
    snorm = rng.choice(["max", "probor"])
    lines = [f"system r {{ and = {tnorm}  or = {snorm}  implication = {rng.choice(['min', 'prod'])}"
             f"  aggregation = {rng.choice(['max', 'probor', 'sum'])}"
             f"  resolution = {101 if matlab else int(rng.integers(11, 80))}"
             f"  type_reduction = {rng.choice(['karnik_mendel', 'ekm', 'iasc', 'eiasc'])} }}"]
    terms: dict[str, list[str]] = {}
    for i in range(n_in):
        lo = float(round(rng.uniform(-5, 5), 2))
        hi = lo + float(round(rng.uniform(0.5, 10), 2))
        names = [f"t{k}" for k in range(int(rng.integers(2, 4)))]
        terms[f"x{i}"] = names
        body = "  ".join(_term(rng, n, lo, hi, matlab) for n in names)
        lines.append(f"input x{i} [{number(lo)}, {number(hi)}] {{ {body} }}")
    outs = ["o0", "o1"] if rng.uniform() < 0.4 else ["o0"]
    out_terms = ["a", "b", "c"]
    for o in outs:
        default = (f" default {number(float(round(rng.uniform(0, 1), 3)))}"
                   if rng.uniform() < 0.5 and not matlab else "")
        if sugeno:
            body = []
            for n in out_terms:
                if rng.uniform() < 0.5:
                    body.append(f"{n} = constant({number(float(round(rng.uniform(0, 1), 3)))})")
                else:
                    cs = ", ".join(number(float(round(c, 3))) for c in rng.uniform(-0.3, 0.3, n_in + 1))
                    body.append(f"{n} = linear({cs})")
        else:
            body = [_term(rng, n, 0.0, 1.0, matlab) for n in out_terms]
        lines.append(f"output {o} [0, 1]{default} {{ {'  '.join(body)} }}")
    rules = []
    for _ in range(int(rng.integers(1, 7))):
        lits = []
        for i in rng.permutation(n_in)[: int(rng.integers(1, n_in + 1))]:
            name = f"x{i}"
            hedge = "" if matlab else rng.choice(["", "very ", "somewhat "])
            neg = "not " if rng.uniform() < 0.2 else ""
            lits.append(f"{name} is {neg}{hedge}{rng.choice(terms[name])}")
        joint = " and " if rng.uniform() < 0.7 else " or "
        ante = joint.join(lits)
        if rng.uniform() < 0.15 and not matlab:
            ante = f"not ({ante})"
        concl = ", ".join(f"{o} is {rng.choice(out_terms)}" for o in outs if rng.uniform() < 0.8) \
            or f"{outs[0]} is a"
        weight = f" weight {number(float(round(rng.uniform(0.2, 1), 2)))}" if rng.uniform() < 0.3 else ""
        rules.append(f"if {ante} then {concl}{weight}")
    lines.append("rules {\n" + "\n".join(rules) + "\n}")
    return "\n".join(lines)
