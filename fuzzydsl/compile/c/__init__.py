"""C backend: a ``.h``/``.c`` pair from the jinja2 templates in ``templates/``.

``generate_c(system, float_type="double", mode="exact")`` returns ``{"<sys>.h": text,
"<sys>.c": text}``; ``write_c(files, directory)`` writes them atomically.

The C API (``<sys>`` is the mangled system name, see ``fuzzydsl.compile.names``)::

    typedef struct fz_<sys>_in  { double <input>;  ... } fz_<sys>_in;   (float with --float float)
    typedef struct fz_<sys>_out { double <output>; ... } fz_<sys>_out;
    void fz_<sys>_eval(const fz_<sys>_in *in, fz_<sys>_out *out);
    void fz_<sys>_eval_batch(const fz_<sys>_in *in, fz_<sys>_out *out, long n);
    int  fz_<sys>_check(const fz_<sys>_in *in);     0, or 1 + the index of a rejected input
    extern const char *const fz_<sys>_input_names[], fz_<sys>_input_units[], ... (UTF-8)

A system with fuzzylite's rule-by-rule semantics (``System.sequential``: rule blocks, rules
testing outputs, consequent hedges, Tsukamoto, locks) is written out block by block in the order
of ``engine/sequential.py`` (``sequential.py`` here), into one strength per (rule, consequent)
that the output blocks below reduce. With ``lock_previous`` outputs the header adds::

    typedef struct fz_<sys>_state { double <output>; ... } fz_<sys>_state;  (held values)
    void fz_<sys>_reset(fz_<sys>_state *st);       each held value = the output's default (NAN: none)
    void fz_<sys>_eval_state(fz_<sys>_state *st, const fz_<sys>_in *in, fz_<sys>_out *out);

``fz_<sys>_eval`` then starts from a fresh state every call, ``fz_<sys>_eval_batch`` takes its
points as one series from a fresh state (``Engine.evaluate`` of the batch with a new state).

C99, no allocation, no mutable globals (tables are ``static const``), ``<math.h>`` only in
exact mode and nothing at all in lut mode.

Exact mode reproduces the engine step by step, with the same formulas in the same order so that
double results agree to rounding (tested to 1e-9 of the output range): the engine's trapezoid
formula for triangle/trapezoid inputs, membership.py's for the others, the norms and hedges of
norms.py, the and/or groups folded input by input as the engine folds them (identities kept
where a norm does not return its operand exactly), postfix programs for general antecedents.
Where an input's terms are triangles/trapezoids, the sparse firing (``sparse.py``) computes only
the degrees that can be non-zero at the point and visits only the rules that can fire (the
same values: the others are exactly 0), with one quotient per degree, the closed-form groups
of the output terms that can fire on the point's segments only, and a lookup where every
degree is 0 or 1. Per output one of:

* max aggregation, min implication: the exact centroid of μ(x) = max_t min(h_t, μ_t(x)). Where
  at most two output terms overlap and their lines rise from 0 (partitions of triangles and
  trapezoids), a closed form by inclusion–exclusion: per term and per overlapping pair a
  polynomial in the clipped level (``closed.py``). Otherwise the output terms are cut into pieces (breakpoints and pairwise crossings, as ``defuzz.Pieces``) on
  which every term is one line and the lines keep one order; on a piece the aggregate is
  Σ_k clamp(l_k − M_k, 0, h_k − M_k) over the lines from the top (M_k: the running max of the
  levels above), and each such band is integrated in closed form (no cancellation, so float
  stays accurate for weak firing);
* max aggregation, prod implication: per piece the upper envelope of the scaled lines h_t·l_t,
  split at their crossings, integrated exactly;
* sum aggregation: Σ_t W_t·∫μ_t (prod) or Σ_r ∫min(w_r, μ_t_r) (min), in closed form;
* sampled defuzzifiers (centroid, bisector, mom, som, lom, and every aggregate that is not
  piecewise linear): the engine's sample points and sampled term memberships as const tables,
  the aggregate on them, then MATLAB's discrete rules (``fuzzydsl.defuzz``);
* Takagi-Sugeno: weighted average / weighted sum of the constant or linear terms.

Lut mode embeds a ``LookupTable`` (``fuzzydsl.compile.lut``) and interpolates multilinearly:
a uniform axis finds its cell arithmetically, a non-uniform one by a branchless binary search in
its ``static const`` node array (with the inverse cell widths beside it, so no division).

The generator is split by what it writes: ``literals`` (numbers and comments), ``gen`` (the
shared state and context), ``firing`` (memberships, norms, rule strengths), ``sequential`` (the
rule-by-rule firing, Tsukamoto outputs, held and clamped values), ``sparse`` (the
sparse firing), ``outputs`` (the per-output defuzzification blocks), ``closed`` (the max-min
closed form), ``lut_mode`` (the embedded table). ``fz_<sys>_eval_batch`` is the batch entry
point ``compile/native.py`` calls through ctypes; its signature is unchanged.
"""

from __future__ import annotations

import functools
import re
from collections import Counter
from pathlib import Path
from typing import Any

from jinja2 import Environment, PackageLoader, StrictUndefined, Template

from ...model import System
from ..atomic import write_files
from ..errors import CompileError
from ..lut import LookupTable
from ..lut_firing import FiringTable
from ..pair import stamp
from .firing_table import FiringTableMode
from .literals import FLT_MAX, MAX_STRING, Num
from .lut_mode import LutMode
from .outputs import MAX_SAMPLES
from .sequential import SequentialFiring
from .sparse import Sparse

__all__ = ["FLT_MAX", "MAX_SAMPLES", "MAX_STRING", "Num", "generate_c", "write_c"]


class _Gen(SequentialFiring, Sparse, LutMode, FiringTableMode):
    """Everything the templates need, computed from the IR and the engine's plans."""


@functools.lru_cache(maxsize=None)
def _env() -> Environment:  # one per process: loading and compiling the templates is the cost
    env = Environment(loader=PackageLoader("fuzzydsl.compile", "templates"),
                      undefined=StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                      keep_trailing_newline=True, autoescape=False)
    return env



def generate_c(system: System, *, float_type: str = "double", mode: str = "exact",
               table: LookupTable | FiringTable | None = None,
               firing: str = "auto") -> dict[str, str]:
    """The ``{"<sys>.h": ..., "<sys>.c": ...}`` pair (see the module docstring).

    ``mode="lut"`` embeds ``table`` (compiled with ``compile_lut`` when not given).
    ``firing``: ``"auto"`` takes the sparse firing of ``sparse.py`` where it applies and pays
    off, ``"sparse"`` wherever it applies, ``"dense"`` never (every rule strength written out).
    All three give the same results (the benchmark's side-by-side rows and the tests' check).
    A system with fuzzylite's rule-by-rule semantics has one firing, written block by block
    (``sequential.py``), whatever ``firing`` says."""
    if firing not in ("auto", "sparse", "dense"):
        raise CompileError(f"firing must be auto, sparse or dense; got {firing!r}")
    from ...type2.fou import is_type2
    if is_type2(system):  # interval type-2: its own generator, the same API (fuzzydsl.type2.c)
        from ...type2.c import generate as generate_type2
        return generate_type2(system, float_type=float_type, mode=mode)
    if float_type not in ("double", "float"):
        raise CompileError(f"--float must be float or double; got {float_type!r}")
    if mode not in ("exact", "lut"):
        raise CompileError(f"--mode must be exact or lut; got {mode!r}")
    g = _Gen(system, float_type, mode)
    g.check_float_range()
    ctx = g.context()
    # names and units beyond a C99 string literal's 4095 characters: char arrays (g.string)
    for key, texts in (("input_names", [v.name for v in system.inputs]),
                       ("input_units", [v.unit or "" for v in system.inputs]),
                       ("output_names", [v.name for v in system.outputs]),
                       ("output_units", [v.unit or "" for v in system.outputs])):
        ctx[key] = [g.string(t) for t in texts]
    ctx["long_strings"] = g.long_strings
    env = _env()
    firing_form = (mode == "lut" and table is not None
                   and getattr(table, "meta", {}).get("form") == "firing")
    if firing_form and system.sequential is not None:
        from ..errors import located

        raise located(system, f"a firing table cannot drive the C of {system.sequential} (their "
                      "strengths are per consequent, rule block by rule block)",
                      system.name_span, hint="use --mode exact, or an output table")
    if firing_form and table is not None:
        # the strengths from the firing table, then the exact mode's output blocks
        g.tables = []
        ctx["input_lines"] = []
        ctx["firing_lines"], fire_tables = g.firing_table_lines(table)
        ctx["blocks"] = [g.output_block(o) for o in range(g.ir.n_outputs)]
        ctx["input_tables"] = fire_tables + g.tables
        ctx["needs"] = g.needs
        ctx["mode_comment"] = (f"lut ({g.real}), firing table: rule strengths by simplex "
                               f"interpolation, exact output stage; recorded max error " +
                               ", ".join(f"'{o}' {e:.3g}" for o, e in
                                         zip(table.output_names, table.max_error)))
        body = _render_pruned(env.get_template("exact.c.j2"), ctx)
    elif mode == "exact":
        g.tables = []
        if g.seq is not None:  # fuzzylite's rule-by-rule semantics (sequential.py)
            ctx["input_lines"] = g.seq_inputs_code()
            ctx["firing_lines"] = g.seq_firing_code()
            ctx["blocks"] = [g.output_block(o) for o in range(g.ir.n_outputs)]
        elif firing != "dense" and g.plan_sparse(force=firing == "sparse"):
            # the blocks first: they say which levels and rule strengths the rule loop fills
            ctx["blocks"] = [g.output_block(o) for o in range(g.ir.n_outputs)]
            ctx["input_lines"] = g.sparse_decls() + g.sparse_inputs_code()
            ctx["firing_lines"] = g.sparse_firing_code()
        else:
            ctx["input_lines"], _ = g.inputs_code()
            ctx["firing_lines"] = g.firing_code()
            ctx["blocks"] = [g.output_block(o) for o in range(g.ir.n_outputs)]
        ctx["input_tables"] = g.tables
        ctx["needs"] = g.needs
        body = _render_pruned(env.get_template("exact.c.j2"), ctx)
    else:
        if table is None:
            from ..lut import compile_lut

            table = compile_lut(system)
        assert isinstance(table, LookupTable)  # a firing table took the branch above
        ctx.update(g.lut_context(table))
        ctx["mode_comment"] += (f"; grid {ctx['grid_comment']}; recorded max error "
                                f"{ctx['error_comment']}")
        body = env.get_template("lut.c.j2").render(**ctx)
    header = env.get_template("header.h.j2").render(**ctx)
    # one hash in both halves: a pair mixed by an interrupted write stops the C compiler
    return stamp({f"{g.sys_cname}.h": header, f"{g.sys_cname}.c": body})


_CODE_NOISE = re.compile(r'/\*.*?\*/|"(?:[^"\\\n]|\\.)*"', re.DOTALL)
_LOCAL = re.compile(r"const \w+ (\w+) = ")
_TABLE = re.compile(r"static const \w+ (\w+)\[")


_IDENT_USE = re.compile(r"(?<![\w.])(?<!->)[A-Za-z_]\w*")


def _uses(code: str) -> Counter[str]:
    """How often each identifier occurs in the code (a struct member ``->name`` does not)."""
    return Counter(_IDENT_USE.findall(code))


def _render_pruned(template: Template, ctx: dict[str, Any]) -> str:
    """Render, then drop what nothing reads (a membership row that only an ``any`` hedge saw, a
    table or helper function left without users), until nothing changes: the file builds under
    -Wall -Wextra -Werror whatever the rules use."""
    while True:
        body: str = template.render(**ctx)
        uses = _uses(_CODE_NOISE.sub(" ", body))
        changed = False
        for key in ("input_lines", "firing_lines"):
            keep = [ln for ln in ctx[key]
                    if not ((m := _LOCAL.match(ln)) and uses[m.group(1)] <= 1)]
            changed |= len(keep) != len(ctx[key])
            ctx[key] = keep
        for tables in [ctx["input_tables"]] + [b["tables"] for b in ctx["blocks"]]:
            keep = [t for t in tables
                    if not ((m := _TABLE.match(t[0])) and uses[m.group(1)] <= 1)]
            changed |= len(keep) != len(tables)
            tables[:] = keep
        unused = {k for k in ctx["needs"] if uses[f"fz_{k}"] <= 1}
        changed |= bool(unused)
        ctx["needs"] -= unused
        if not changed:
            return body


def write_c(files: dict[str, str], directory: str | Path) -> list[Path]:
    """Write the pair into ``directory`` (created when missing), each file atomically."""
    d = Path(directory)
    if d.exists() and not d.is_dir():
        raise CompileError("exists and is not a directory; --target c writes a .h/.c pair into "
                           "a directory", path=str(d))
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CompileError(f"cannot create the output directory: {exc.strerror or exc}",
                           path=str(d)) from None
    targets = {d / name: text.encode("utf-8") for name, text in files.items()}
    write_files(targets)
    return list(targets)
