"""Random systems in fuzzylite's vocabulary (its own profile: ``generate.py``'s default corpus,
which tests/fuzz/known.json depends on, is untouched). Each seed gives ``.fz`` text with rule
blocks (own and/or, every activation method, some disabled), rules that test outputs, hedged and
negated consequents, Mamdani, Takagi-Sugeno and Tsukamoto outputs, lock_previous / lock_range,
disabled variables and inputs without terms; and points to evaluate in order (a time series, for
lock_previous).

``sigmoid=False`` keeps sigmoids out of Tsukamoto outputs; ``peer=True`` keeps to what
pyfuzzylite means the same way: fuzzylite inverts every term that a rule concluded, also at
degree 0, where a sigmoid's inverse is infinite (its weighted average is then NaN), and a curve at
a summed degree above 1 (NaN again); fuzzydsl gives degree-0 terms no weight and takes a curve's
degree at most 1 (docs/language.md, Tsukamoto).
"""

from __future__ import annotations

import random

TNORMS = ("min", "prod", "bounded_difference", "einstein_product", "hamacher_product")
SNORMS = ("max", "probor", "bounded_sum", "einstein_sum", "hamacher_sum", "normalized_sum")
HEDGES = ("very", "somewhat", "extremely", "seldom")


def _partition(rng: random.Random, names: list[str], lo: float, hi: float) -> list[str]:
    n = len(names)
    step = (hi - lo) / (n - 1)
    out = []
    for i, name in enumerate(names):
        c = lo + i * step
        a, b = c - step * rng.uniform(0.8, 1.3), c + step * rng.uniform(0.8, 1.3)
        if rng.random() < 0.25:
            out.append(f"{name} = gaussian({c:.6g}, {step * rng.uniform(0.4, 0.7):.6g})")
        else:
            out.append(f"{name} = triangle({a:.6g}, {c:.6g}, {b:.6g})")
    return out


def system(seed: int, sigmoid: bool = True, peer: bool = False) -> str:
    """``peer``: what pyfuzzylite means the same way (no sigmoid in Tsukamoto outputs, the
    aggregation max, outputs tested only when Mamdani: an output's summed degree may pass 1,
    which fuzzydsl caps at 1 and fuzzylite does not)."""
    rng = random.Random(f"vocab-{seed}")
    sigmoid = sigmoid and not peer
    agg = "max" if peer else rng.choice(("max", "sum"))
    lines = [f"system vocab{seed} {{ and = {rng.choice(TNORMS)}  or = {rng.choice(SNORMS)}  "
             f"implication = {rng.choice(('min', 'prod'))}  aggregation = {agg} }}"]
    inputs: dict[str, list[str]] = {}
    for i in range(rng.randint(1, 3)):
        name, names = f"x{i}", ["a", "b", "c", "d"][: rng.randint(2, 4)]
        flag = " enabled false" if rng.random() < 0.1 else ""
        lines.append(f"input {name} [0, 1]{flag} {{ " + "  ".join(_partition(rng, names, 0, 1)) + " }")
        inputs[name] = names
    if rng.random() < 0.3:
        lines.append("input spare [-1, 1] { }")  # read by nothing: an input without terms
    outputs: dict[str, tuple[str, list[str]]] = {}
    for j in range(rng.randint(1, 3)):
        name = f"y{j}"
        kind = rng.choice(("mamdani", "mamdani", "sugeno", "tsukamoto"))
        opts = ""
        if rng.random() < 0.3:
            opts += " lock_previous true"
        if rng.random() < 0.3:
            opts += " lock_range true"
        if rng.random() < 0.05:
            opts += " enabled false"
        if kind == "mamdani":
            names = ["lo", "mid", "hi"]
            res = rng.choice(("", " resolution 51", " resolution exact"))
            terms = _partition(rng, names, 0, 10)
            if "gaussian" in " ".join(terms) and "exact" in res:
                res = ""
            lines.append(f"output {name} [0, 10] default 5{res}{opts} {{ " + "  ".join(terms) + " }")
        elif kind == "sugeno":
            names = ["lo", "mid", "hi"]
            terms = [f"{n} = constant({rng.uniform(-2, 12):.6g})" for n in names]
            d = rng.choice(("weighted_average", "weighted_sum"))
            lines.append(f"output {name} [0, 10] default 5 defuzzifier {d}{opts} {{ "
                         + "  ".join(terms) + " }")
        else:
            names = ["down", "up"]
            # peer: ramps only (fuzzylite inverts a curve at a summed degree above 1 into NaN)
            shapes = ["ramp"] + ([] if peer else ["s_shape"]) + (["sigmoid"] if sigmoid else [])
            up = rng.choice(shapes)
            u = (f"up = sigmoid({rng.uniform(3, 7):.6g}, {rng.uniform(1, 3):.6g})" if up == "sigmoid"
                 else f"up = {up}({rng.uniform(0, 3):.6g}, {rng.uniform(7, 10):.6g})")
            dn = rng.choice(("ramp",) if peer else ("ramp", "z_shape"))
            dterm = (f"down = ramp({rng.uniform(7, 10):.6g}, {rng.uniform(0, 3):.6g})" if dn == "ramp"
                     else f"down = z_shape({rng.uniform(0, 3):.6g}, {rng.uniform(7, 10):.6g})")
            d = rng.choice(("weighted_average", "weighted_average", "weighted_sum"))
            lines.append(f"output {name} [0, 10] default 5 defuzzifier {d}{opts} {{ {dterm}  {u} }}")
        outputs[name] = (kind, names)
    concluded: list[tuple[str, str]] = []  # (output, term) some earlier rule concludes
    live_inputs = list(inputs)
    for b in range(rng.randint(1, 3)):
        settings = []
        if rng.random() < 0.4:
            settings.append(f"and = {rng.choice(TNORMS)}")
        if rng.random() < 0.3:
            settings.append(f"or = {rng.choice(SNORMS)}")
        act = rng.choice(("general", "general", "first", "last", "highest", "lowest",
                          "proportional", "threshold"))
        if act in ("first", "last"):
            settings.append(f"activation = {act}({rng.randint(1, 3)}, {rng.choice((0, 0.1, 0.3))})")
        elif act in ("highest", "lowest"):
            settings.append(f"activation = {act}({rng.randint(1, 3)})")
        elif act == "threshold":
            cmp = rng.choice(("<", "<=", ">", ">=", "!="))
            settings.append(f'activation = threshold("{cmp}", {rng.choice((0.1, 0.3, 0.5))})')
        elif act == "proportional":
            settings.append("activation = proportional")
        if rng.random() < 0.1:
            settings.append("enabled = false")
        body = []
        for _ in range(rng.randint(2, 6)):
            props = []
            for _ in range(rng.randint(1, 2)):
                if concluded and rng.random() < 0.25:
                    var, term = rng.choice(concluded)
                else:
                    var = rng.choice(live_inputs)
                    term = rng.choice(inputs[var])
                hedge = rng.choice(("", "", "", "not ", "very ", "somewhat "))
                props.append(f"{var} is {hedge}{term}")
            joiner = rng.choice((" and ", " or "))
            cons: list[str] = []
            for out in rng.sample(list(outputs), rng.randint(1, min(2, len(outputs)))):
                term = rng.choice(outputs[out][1])
                hedge = rng.choice(("", "", "", "very ", "not ", "extremely "))
                if peer and any(" is " in c and c.split(" is ")[1].count(" ") for c in cons):
                    hedge = ""  # FLL can carry one hedged consequent a rule (write.py)
                cons.append(f"{out} is {hedge}{term}")
                if not peer or outputs[out][0] == "mamdani":
                    concluded.append((out, term))
            weight = f" weight {rng.choice((0.5, 0.8))}" if rng.random() < 0.2 else ""
            body.append(f"    if {joiner.join(props)} then {', '.join(cons)}{weight}")
        lines.append(f"rules b{b} {{\n    " + "  ".join(settings) + "\n" + "\n".join(body) + "\n}")
    return "\n".join(lines) + "\n"


def points(seed: int, names: list[str], n: int = 24) -> list[dict[str, float]]:
    rng = random.Random(f"vocab-points-{seed}")
    out = []
    for _ in range(n):
        p = {name: rng.uniform(0, 1) for name in names}
        if "spare" in p:
            p["spare"] = rng.uniform(-1, 1)
        out.append(p)
    return out
