"""The generated C of systems with fuzzylite's rule-by-rule semantics (``System.sequential``:
rule blocks with their own operators and activation, disabled parts, rules testing outputs,
hedged consequents, Tsukamoto outputs, lock_previous / lock_range) against the reference engine
(``engine/sequential.py``).

Random systems of fuzzylite's vocabulary (``tests/fuzz/vocab_generate.py``) are compiled warning
free by gcc and clang (-std=c99 -Wall -Wextra -Werror -pedantic) and evaluated as one time series
(``fz_<sys>_eval_batch``: one fresh state through the points, as ``Engine.evaluate`` of the batch
with a fresh ``State``) on random points and the corners of the input box:

- double: every output within 1e-9 of its range of the engine's;
- float: the float type's rounding moves a degree by ~1e-7, which an activation decision
  (threshold, first/last, highest/lowest), a held value or a Tsukamoto inverse (infinite slope at
  1) can turn into a jump, so float is held to FLOAT_TOL (1e-5) of the range at FLOAT_SHARE
  (99 %) of the points of each output, to FLOAT_MAX (1e-3) at all, and never NaN. Measured on
  these 40 systems: median 2e-8, 99.9 % within 1e-6, the worst 1.5e-4 (one point of seed 28).

A stateful system is also run point by point through one caller-owned state
(``fz_<sys>_eval_state``) against ``Engine.evaluate(point, state=...)``."""

from __future__ import annotations

import ctypes
import itertools
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import fuzzydsl  # noqa: E402
from fuzzydsl.compile.c import generate_c  # noqa: E402
from fuzzydsl.engine import Engine  # noqa: E402
from fuzzydsl.errors import FuzzyError  # noqa: E402
from fuzzydsl.parser import parse  # noqa: E402
from tests.fuzz.vocab_generate import points as vocab_points  # noqa: E402
from tests.fuzz.vocab_generate import system as vocab_system  # noqa: E402

COMPILERS = [c for c in ("gcc", "clang") if shutil.which(c)]
pytestmark = pytest.mark.skipif(not COMPILERS, reason="neither gcc nor clang")
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-fPIC", "-shared"]
SEEDS = range(40)
N_POINTS = 200
DOUBLE_TOL = 1e-9
FLOAT_TOL = 1e-5
FLOAT_SHARE = 0.99
FLOAT_MAX = 1e-3


def _build(files: dict[str, str], cc: str, where: Path) -> ctypes.CDLL:
    where.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (where / name).write_text(text, encoding="utf-8")
    src = next(where / n for n in files if n.endswith(".c"))
    lib = where / "lib.so"
    r = subprocess.run([cc, *FLAGS, str(src), "-o", str(lib), "-lm"], capture_output=True,
                       text=True)
    assert r.returncode == 0 and not r.stderr.strip(), f"{cc}:\n{r.stderr}"
    return ctypes.CDLL(str(lib))


def _cname(files: dict[str, str]) -> str:
    return Path(next(n for n in files if n.endswith(".c"))).stem


def _batch(lib: ctypes.CDLL, cname: str, X: np.ndarray, n_out: int, real: str) -> np.ndarray:
    """fz_<sys>_eval_batch on the rows of X (one series)."""
    dt = np.float64 if real == "double" else np.float32
    xin = np.ascontiguousarray(X, dtype=dt)
    out = np.empty((len(X), n_out), dtype=dt)
    fn = getattr(lib, f"fz_{cname}_eval_batch")
    fn.restype = None
    fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long]
    fn(xin.ctypes.data, out.ctypes.data, len(X))
    return out.astype(np.float64)


def _points(system: fuzzydsl.System, seed: int) -> np.ndarray:
    """N_POINTS random points (vocab_generate's), then every corner of the input box."""
    names = [v.name for v in system.inputs]
    rand = [[p[n] for n in names] for p in vocab_points(seed, names, N_POINTS)]
    corners = [list(c) for c in itertools.product(*[(v.low, v.high) for v in system.inputs])]
    return np.array(rand + corners, dtype=float)


def _engine(system: fuzzydsl.System, X: np.ndarray) -> np.ndarray:
    engine = Engine(system)
    got = engine.evaluate({v.name: X[:, i] for i, v in enumerate(system.inputs)},
                          state=engine.new_state())
    return np.column_stack([np.asarray(got[o.name], dtype=float) for o in system.outputs])


def _scale(system: fuzzydsl.System) -> np.ndarray:
    return np.array([o.high - o.low for o in system.outputs])


def _constructs(system: fuzzydsl.System) -> set[str]:
    """What of fuzzylite's vocabulary the system uses, for the coverage check."""
    found = {f"activation {b.activation}" for b in system.blocks}
    found |= {"disabled block" for b in system.blocks if not b.enabled}
    for o in system.outputs:
        found |= {w for w, on in (("tsukamoto", o.is_tsukamoto), ("lock_previous", o.lock_previous),
                                  ("lock_range", o.lock_range), ("disabled output", not o.enabled))
                  if on}
    outs = {o.name for o in system.outputs}
    for r in system.rules:
        if any(c.hedges for c in r.consequents):
            found.add("hedged consequent")
        if any(p.variable in outs for p in fuzzydsl.model.propositions(r.antecedent)):
            found.add("rule testing an output")
    return found


def test_random_vocabulary_systems_match_the_engine(tmp_path: Path) -> None:
    exercised = compared = 0
    seen: set[str] = set()
    for seed in SEEDS:
        system = parse(vocab_system(seed))  # as tests/fuzz/test_vocab.py: no lint
        compared += 1
        exercised += system.sequential is not None
        seen |= _constructs(system)
        X = _points(system, seed)
        want = _engine(system, X)
        scale = _scale(system)
        for real in ("double", "float"):
            files = generate_c(system, float_type=real, mode="exact")
            for cc in COMPILERS:
                lib = _build(files, cc, tmp_path / f"{seed}-{real}-{cc}")
                got = _batch(lib, _cname(files), X, len(system.outputs), real)
                assert not np.isnan(got).any(), (seed, real, cc)
                err = np.abs(got - want) / scale
                if real == "double":
                    assert err.max() <= DOUBLE_TOL, (seed, cc, float(err.max()),
                                                     np.unravel_index(err.argmax(), err.shape))
                else:
                    share = np.mean(err <= FLOAT_TOL, axis=0)
                    assert share.min() >= FLOAT_SHARE, (seed, cc, share)
                    assert err.max() <= FLOAT_MAX, (seed, cc, float(err.max()))
    assert compared == len(SEEDS)
    # the generator's systems are (nearly) all sequential: the new path carried the comparison
    assert exercised >= 30, exercised
    every = {f"activation {a}" for a in ("general", "first", "last", "highest", "lowest",
                                         "proportional", "threshold")}
    every |= {"disabled block", "tsukamoto", "lock_previous", "lock_range", "disabled output",
              "hedged consequent", "rule testing an output"}
    assert every <= seen, every - seen


def test_a_series_through_one_state_matches_the_engine(tmp_path: Path) -> None:
    stateful = 0
    for seed in SEEDS:
        system = parse(vocab_system(seed))
        if not system.stateful:
            continue
        stateful += 1
        files = generate_c(system, float_type="double", mode="exact")
        cname = _cname(files)
        lib = _build(files, COMPILERS[0], tmp_path / f"state-{seed}")

        fields = [(v.name, ctypes.c_double) for v in system.inputs]
        In = type("In", (ctypes.Structure,), {"_fields_": [(f"f{i}", ctypes.c_double)
                                                           for i in range(len(fields))]})
        Out = type("Out", (ctypes.Structure,), {"_fields_": [(f"f{j}", ctypes.c_double)
                                                             for j in range(len(system.outputs))]})
        held = sum(o.lock_previous for o in system.outputs)
        State = type("State", (ctypes.Structure,), {"_fields_": [(f"f{j}", ctypes.c_double)
                                                                 for j in range(held)]})
        st = State()
        getattr(lib, f"fz_{cname}_reset")(ctypes.byref(st))
        step = getattr(lib, f"fz_{cname}_eval_state")
        engine = Engine(system)
        est = engine.new_state()
        X = _points(system, seed)
        scale = _scale(system)
        holds = 0
        for row in X:
            p = {v.name: float(row[i]) for i, v in enumerate(system.inputs)}
            want = engine.evaluate(p, state=est)
            xin, out = In(*row), Out()
            step(ctypes.byref(st), ctypes.byref(xin), ctypes.byref(out))
            for j, o in enumerate(system.outputs):
                assert abs(getattr(out, f"f{j}") - want[o.name]) <= DOUBLE_TOL * scale[j], \
                    (seed, o.name, p)
                holds += bool(o.lock_previous and want.fallback[o.name])
        # the held values, as the engine's state has them
        fresh = {o.name: st_v for o, st_v in zip([o for o in system.outputs if o.lock_previous],
                                                  [getattr(st, f"f{j}") for j in range(held)])}
        for name, v in fresh.items():  # NaN in both: nothing held yet (no value, no default)
            w = est.previous[name]
            assert (np.isnan(v) and np.isnan(w)) or abs(v - w) <= DOUBLE_TOL * 10, (seed, name)
        # and a fresh eval never holds: each call starts from the defaults
        one = getattr(lib, f"fz_{cname}_eval")
        out = Out()
        one(ctypes.byref(In(*X[-1])), ctypes.byref(out))
        want1 = engine.evaluate({v.name: float(X[-1][i]) for i, v in enumerate(system.inputs)})
        for j, o in enumerate(system.outputs):
            assert abs(getattr(out, f"f{j}") - want1[o.name]) <= DOUBLE_TOL * scale[j]
    assert stateful >= 5, stateful


HELD = """system s { }
input x [0, 1] { a = triangle(0, 0.2, 0.4) }
output y [0, 1] default 0.5 lock_previous true { lo = triangle(0, 0.2, 0.5) }
rules { if x is a then y is lo }
"""


def test_the_header_documents_the_state(tmp_path: Path) -> None:
    s = fuzzydsl.loads(HELD)
    files = generate_c(s)
    h = files["s.h"]
    assert "fz_s_state" in h and "fz_s_reset" in h and "fz_s_eval_state" in h
    assert "lock_previous" in h
    lib = _build(files, COMPILERS[0], tmp_path / "h")
    X = np.array([[0.1], [0.9], [0.9], [0.2], [0.95]])
    got = _batch(lib, "s", X, 1, "double")[:, 0]
    want = _engine(s, X)[:, 0]
    assert np.allclose(got, want, rtol=0, atol=1e-12)
    assert got[1] == got[0] and got[2] == got[0]  # held, not the default 0.5
    assert got[4] == got[3]


def test_a_firing_table_of_a_sequential_system_is_refused_located() -> None:
    from fuzzydsl.compile.lut_firing import compile_firing

    plain = """system s { }
input x [0, 1] { a = triangle(0, 0.2, 0.4) }
output y [0, 1] { lo = triangle(0, 0.2, 0.5) }
rules { if x is a then y is lo }
"""
    # the table of the plain system, handed with its lock_range twin (the table's own compiler
    # refuses a sequential system before this)
    table = compile_firing(fuzzydsl.loads(plain), 5)
    s = fuzzydsl.loads(plain.replace("[0, 1] {", "[0, 1] lock_range true {", 2)
                       .replace("input x [0, 1] lock_range true", "input x [0, 1]"))
    assert s.sequential is not None
    with pytest.raises(FuzzyError) as info:
        generate_c(s, mode="lut", table=table)
    assert "firing table" in info.value.message and info.value.span is not None


def test_pyfuzzylite_examples_match_the_engine_in_c(tmp_path: Path) -> None:
    """Every pyfuzzylite example that imports compiles to C, which matches the engine to 1e-6
    of each output's range on the .fld's input rows (one series); the sequential ones count."""
    sys.path.insert(0, str(ROOT / "tests" / "interop"))
    import fuzzylite_examples as fx

    from fuzzydsl.interop.fll import loads as fll_loads

    base = fx.examples_dir()
    if base is None:
        pytest.skip("pyfuzzylite examples not unpacked (tests/interop/fetch_fuzzylite_examples.sh)")
    built = sequential = 0
    for fll in sorted(base.rglob("*.fll")):
        try:
            system = fll_loads(fll.read_text(), str(fll)).system
        except FuzzyError:
            continue  # the importer's refusals are test_fuzzylite_examples.py's
        fld = fll.with_suffix(".fld")
        if not fld.exists():
            continue
        header, data = fx.read_fld(fld)
        X = data[:200, : len(system.inputs)]
        files = generate_c(system, float_type="double", mode="exact")
        # one folder per file: a library path loaded twice is the first library (dlopen)
        lib = _build(files, COMPILERS[0], tmp_path / "-".join(fll.relative_to(base).parts))
        got = _batch(lib, _cname(files), X, len(system.outputs), "double")
        err = np.abs(got - _engine(system, X)) / _scale(system)
        assert err.max() <= 1e-6, (fll.name, float(err.max()))
        built += 1
        sequential += system.sequential is not None
    assert built >= 59, built  # measured: all 59 that import (pyfuzzylite 8.0.6)
    assert sequential >= 4, sequential  # laundry, the two chained dimmers, sugeno_tip_calculator


# what the generator does not write: 'any', not (...), nested and/or, a rule block concluding
# only a disabled block's outputs, Tsukamoto concave and sigmoid terms, sampled defuzzifiers (mom,
# bisector), a Takagi-Sugeno output tested by later rules, threshold "==", drastic_product,
# nilpotent_maximum
HAND = [
"""system hand { and = prod  or = probor  implication = min  aggregation = max }
input x [0, 1] { a = triangle(0, 0.3, 0.7)  b = gaussian(0.7, 0.2)  c = ramp(0.2, 0.9) }
input u [-1, 1] { n = triangle(-1, -1, 0.2)  p = triangle(-0.2, 1, 1) }
output y [0, 10] default 3 defuzzifier mom resolution 101 lock_range true { lo = triangle(0, 2, 5)  hi = triangle(4, 8, 10) }
output s [0, 1] { k = constant(0.3)  l = linear(0.5, 0.2, 0.1) }
output z [0, 10] defuzzifier weighted_sum lock_previous true { d = concave(6, 1)  g = sigmoid(5, 2)  r = ramp(1, 9) }
rules b0 {
  and = einstein_product
  activation = threshold("==", 0.5)
  if x is a then s is k
  if x is any c and u is p then s is l
}
rules b1 {
  activation = first(2, 0.2)
  if not (x is a or u is very n) then y is lo weight 0.7
  if x is not seldom b then y is hi, z is somewhat g
  if s is k or u is p then z is d
  if s is l or s is k then z is r
}
rules b2 {
  activation = lowest(2)
  if x is extremely c then y is seldom hi
  if u is n then y is lo
  if z is r then y is very lo
  if x is b then z is not g
}
rules b3 {
  activation = proportional
  or = nilpotent_maximum
  if x is a or u is n then y is hi
  if x is b or u is p then y is lo, z is r
}
""",
"""system chain2 { and = min  or = max  implication = prod  aggregation = sum }
input x [0, 1] { a = triangle(0, 0.3, 0.7)  b = triangle(0.3, 0.7, 1)  c = ramp(0.5, 1) }
output s [0, 1] lock_previous true { k = constant(0.3)  l = linear(0.5, 0.1) }
output y [0, 10] defuzzifier bisector resolution 64 { lo = triangle(0, 2, 5)  hi = triangle(4, 8, 10) }
output t [0, 10] lock_previous true lock_range true defuzzifier weighted_average { d = z_shape(1, 9)  g = s_shape(2, 8) }
rules b0 {
  activation = last(1, 0.1)
  if x is a then s is k
  if x is b then s is l
  if x is c then s is very k
}
rules b1 {
  activation = highest(2)
  and = drastic_product
  if s is k and x is not a then y is lo
  if s is l then y is hi, t is g
  if s is very k or x is b then y is lo, t is d
  if x is c then t is g
}
rules b2 {
  enabled = false
  if x is a then y is hi
}
""",
]


@pytest.mark.parametrize("text", HAND, ids=["hand-a", "hand-b"])
def test_hand_written_systems_match_the_engine(tmp_path: Path, text: str) -> None:
    system = parse(text)
    assert system.sequential is not None
    rng = np.random.default_rng(7)
    X = np.column_stack([rng.uniform(v.low, v.high, N_POINTS) for v in system.inputs])
    X = np.vstack([X] + [np.array(c, dtype=float)[None] for c in
                         itertools.product(*[(v.low, v.high) for v in system.inputs])])
    want = _engine(system, X)
    assert all(len(np.unique(want[:, j])) > 1 or not o.enabled
               for j, o in enumerate(system.outputs) if o.name != "s")  # outputs that move
    for real in ("double", "float"):
        files = generate_c(system, float_type=real)
        for cc in COMPILERS:
            lib = _build(files, cc, tmp_path / f"{real}-{cc}")
            err = np.abs(_batch(lib, _cname(files), X, len(system.outputs), real) - want) \
                / _scale(system)
            assert err.max() <= (DOUBLE_TOL if real == "double" else FLOAT_MAX), (real, cc)


def test_a_block_concluding_only_disabled_outputs_builds_clean(tmp_path: Path) -> None:
    # seed 162 of the peer profile: a highest(n) block whose outputs are all disabled left its
    # degree array unused (-Werror=unused-variable)
    system = parse(vocab_system(162, peer=True))
    files = generate_c(system)
    for cc in COMPILERS:
        _build(files, cc, tmp_path / cc)


def test_the_c_backend_with_a_state_follows_the_series(tmp_path: Path, monkeypatch) -> None:
    """Engine(backend="c") evaluates a batch from a fresh state in C; given a caller's state it
    takes the reference, which carries it from call to call (a kernel call cannot)."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))  # the native library cache
    system = parse(HELD)
    ref, c = Engine(system), Engine(system, backend="c")
    s_ref, s_c = ref.new_state(), c.new_state()
    for x in (0.1, 0.9, 0.9, 0.25, 0.95):  # 0.9 and 0.95: no rule fires, the value is held
        want, got = ref.evaluate({"x": x}, state=s_ref), c.evaluate({"x": x}, state=s_c)
        assert got["y"] == want["y"]
    assert c.evaluate({"x": 0.9})["y"] == 0.5  # no state: the default
    xs = np.array([0.1, 0.9, 0.9, 0.25, 0.95])
    got_b, want_b = c.evaluate({"x": xs})["y"], ref.evaluate({"x": xs}, state=ref.new_state())["y"]
    assert np.allclose(got_b, want_b, rtol=0, atol=1e-12)  # the kernel: one series
    assert got_b[1] == got_b[0] != 0.5


def test_lut_mode_of_stateless_sequential_systems_matches_its_table(tmp_path: Path) -> None:
    """A table of a sequential system without lock_previous embeds like any other (the C no
    longer refuses the system); a stateful one is refused, located, where the table is built."""
    from fuzzydsl.compile.lut import compile_lut

    done = 0
    for seed in SEEDS:
        system = parse(vocab_system(seed))
        if system.stateful:
            with pytest.raises(FuzzyError) as info:
                generate_c(system, mode="lut")
            assert "lock_previous" in info.value.message and info.value.span is not None
            continue
        table = compile_lut(system, 9)
        X = _points(system, seed)
        ref = table.evaluate({v.name: X[:, i] for i, v in enumerate(system.inputs)})
        want = np.column_stack([np.asarray(ref[o.name], dtype=float) for o in system.outputs])
        files = generate_c(system, float_type="double", mode="lut", table=table)
        lib = _build(files, COMPILERS[0], tmp_path / str(seed))
        got = _batch(lib, _cname(files), X, len(system.outputs), "double")
        assert (np.abs(got - want) / _scale(system)).max() <= DOUBLE_TOL, seed
        done += 1
    assert done >= 10, done
