"""``.fz → .fis / .fcl / .fll → .fz``: the same system back, or a refusal that says why.

Per format: export (``UnsupportedError``: refused, with its reason; a ``lost`` entry: the exporter
says the result computes other numbers, which ``fuzzyc convert`` refuses without --allow-lossy:
also a refusal), import the text, print the imported model as ``.fz`` and parse that. The result
must be the same model (``System`` equality ignores where things were written), or compute the
same values: at every test point inside the ranges (outside too unless a ``note`` says that the
other tool clamps differently) each output within 1e-9 · its range of the original, with the same
"nothing fired" flags. Where the engine's values differ but the exact reference gives both systems
the same values (the printer may regroup rules into tables, and a rounding-sensitive tie of the
engine can depend on the order of the rules), the converters kept the meaning: the engine check
reports that tie. Any other exception, at any step, is a failure: an export that the same
tool's importer rejects, or an import the printer cannot write, is a bug of the converters.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .failures import Failure

FORMATS = ("fis", "fcl", "fll")
TOL = 1e-9


def round_trip(system: Any, fmt: str) -> tuple[Any | None, str | None, bool, list[Failure]]:
    """(system back, refusal reason, values may differ outside the ranges, failures)."""
    from fuzzydsl import FuzzyError
    from fuzzydsl.interop.common import NOTE, UnsupportedError, lost
    from fuzzydsl.interop.formats import FORMATS as ALL
    from fuzzydsl.loading import loads

    f = ALL[f".{fmt}"]
    try:
        out = f.dump(system)
    except UnsupportedError as exc:
        return None, str(exc).splitlines()[0], False, []
    except Exception as exc:  # noqa: BLE001 - the finding
        return None, None, False, [Failure(fmt, "exception",
                                           f"export: {type(exc).__name__}: {exc}")]
    if lost(out.losses):
        return None, "lossy: " + "; ".join(l.message for l in lost(out.losses)), False, []
    notes = [l for l in out.losses if l.severity == NOTE]
    try:
        imp = f.load(out.text, f"roundtrip.{fmt}")
    except Exception as exc:  # noqa: BLE001
        if isinstance(exc, FuzzyError) and _refused_by_load(system):
            # the importers validate what they read as `fuzzydsl.load` validates a .fz file
            # (the corpus is loaded with validate=False): refusing a system that load itself
            # refuses is the rule, not a converter bug
            return None, "refused as load refuses the original: " + str(exc).splitlines()[0], \
                False, []
        kind = "refused-own-export" if isinstance(exc, FuzzyError) else "exception"
        return None, None, False, [Failure(fmt, kind, f"import of our own export: "
                                           f"{type(exc).__name__}: {str(exc).splitlines()[0]}",
                                           extra={"text": out.text})]
    if lost(imp.losses):
        return None, "lossy import: " + "; ".join(l.message for l in lost(imp.losses)), False, []
    notes += [l for l in imp.losses if l.severity == NOTE]
    try:
        fz = ALL[".fz"].dump(imp.system).text
        back = loads(fz, "roundtrip.fz", validate=False)
    except Exception as exc:  # noqa: BLE001
        return None, None, False, [Failure(fmt, "exception", f"print/read back: "
                                           f"{type(exc).__name__}: {str(exc).splitlines()[0]}",
                                           extra={"text": out.text})]
    outside = any("range" in l.message or "clamp" in l.message for l in notes)
    return back, None, outside, []


def _refused_by_load(system: Any) -> bool:
    """Whether ``fuzzydsl.load`` would refuse the original system (lint errors at load time)."""
    from fuzzydsl import FuzzyError
    from fuzzydsl.lint import validate

    try:
        validate(system)
    except FuzzyError:
        return True
    return False


def _same_meaning(a: Any, b: Any, p: dict[str, float], outputs: list[Any]) -> bool:
    from .reference import Reference

    try:
        ra, rb = Reference(a).evaluate(p), Reference(b).evaluate(p)
    except Exception:  # noqa: BLE001 - then the engine's verdict stands
        return False
    return all(abs(ra.outputs[o.name].value - rb.outputs[o.name].value) <= TOL * (o.high - o.low)
               and ra.outputs[o.name].fired == rb.outputs[o.name].fired for o in outputs)


def check(system: Any, pts: list[dict[str, float]]) -> tuple[list[Failure], dict[str, str]]:
    """(failures, refusals by format)."""
    from fuzzydsl import FuzzyValueError

    fails: list[Failure] = []
    refused: dict[str, str] = {}
    for fmt in FORMATS:
        back, why, outside_differs, fs = round_trip(system, fmt)
        fails.extend(fs)
        if why is not None:
            refused[fmt] = why
        if back is None or back == system:
            continue
        if [v.name for v in back.inputs] != [v.name for v in system.inputs] or \
                [v.name for v in back.outputs] != [v.name for v in system.outputs]:
            fails.append(Failure(fmt, "variables", "the round trip renamed or reordered "
                                 "variables without saying so"))
            continue
        use = [p for p in pts if not outside_differs or all(
            v.low <= p[v.name] <= v.high for v in system.inputs)]
        for p in use:
            try:
                a = system.engine.evaluate(p, firing=True)
            except FuzzyValueError:
                continue
            except Exception:  # noqa: BLE001 - the engine check reports it
                continue
            try:
                b = back.engine.evaluate(p, firing=True)
            except Exception as exc:  # noqa: BLE001
                fails.append(Failure(fmt, "exception", f"evaluating the round trip: "
                                     f"{type(exc).__name__}: {exc}", point=p))
                break
            bad = [o for o in system.outputs
                   if not np.isclose(a[o.name], b[o.name], rtol=0, atol=TOL * (o.high - o.low))
                   or a.fallback[o.name] != b.fallback[o.name]]
            if bad and _same_meaning(system, back, p, bad):
                # the exact reference says both systems mean the same here: the engine decided a
                # tie differently for, e.g., rules in another order (the engine check reports it)
                bad = []
            if bad:
                o = bad[0]
                fails.append(Failure(fmt, "value", f"after .fz → .{fmt} → .fz: {b[o.name]!r} "
                                     f"(fallback {b.fallback[o.name]}), original {a[o.name]!r} "
                                     f"(fallback {a.fallback[o.name]})", o.name, p,
                                     float(a[o.name]), float(b[o.name])))
                break  # one point per format and system is enough to shrink from
    return fails, refused
