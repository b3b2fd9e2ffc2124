"""Random chains of random systems, for the differential tests of ``fuzzydsl.chain``.

The members are ``tests/fuzz/generate.py``'s systems (its seeded generator, renamed ``m0``,
``m1``, ...); some are written as sections of the chain file, others as files of their own that
the chain file imports. The connections form a random DAG built in member order: each input of
member j is fed by an output of an earlier member (units permitting) or by a chain input (a new
one, or one that already feeds another input of the same unit), and the chain's outputs are a
random choice of the members' outputs (every output of the last member among them).

``RandomChain`` keeps, next to the text, what the test needs to compose the members' own engine
evaluations without ``fuzzydsl.chain``: each member's own text and, per member input, its feed.
"""

from __future__ import annotations

import random
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tests.fuzz.generate import seeded  # noqa: E402
from tests.fuzz.spec import SystemSpec, render  # noqa: E402


@dataclass
class RandomChain:
    text: str  # the chain file
    files: dict[str, str]  # imported file name → its text
    members: list[tuple[str, str]]  # (name, its own .fz text), in a valid evaluation order
    feeds: dict[tuple[str, str], tuple[str, ...]] = field(default_factory=dict)
    # (member, input) → ("input", chain input) | ("link", member, output)
    outputs: list[tuple[str, str, str]] = field(default_factory=list)  # (name, member, output)
    inputs: list[str] = field(default_factory=list)

    def write(self, folder: Path) -> Path:
        for name, text in self.files.items():
            (folder / name).write_text(text, encoding="utf-8")
        path = folder / "chain.fz"
        path.write_text(self.text, encoding="utf-8")
        return path


def _unit(u: str | None) -> str | None:
    return u.strip('"') if u else None


def random_chain(seed: int, max_members: int = 4, load_ok: Any = None) -> RandomChain:
    """A chain of 2..max_members generated systems; ``load_ok(text)`` (optional) filters the
    generator's systems (e.g. those the loader's validation accepts)."""
    rng = random.Random(seed)
    n = rng.randint(2, max_members)
    specs: list[SystemSpec] = []
    k = seed * 1000
    while len(specs) < n:
        spec = seeded(k).with_(name=f"m{len(specs)}", doc=None)
        k += 1
        if load_ok is None or load_ok(render(spec)):
            specs.append(spec)
    texts = [render(s) for s in specs]
    imported = {i for i in range(n) if rng.random() < 0.4}
    chain = RandomChain(text="", files={}, members=[(s.name, t) for s, t in zip(specs, texts)])
    lines: list[str] = []
    in_units: dict[str, str | None] = {}
    chain_inputs: dict[str, list[str]] = {}  # chain input → its targets
    for j, spec in enumerate(specs):
        for v in spec.inputs:
            unit = _unit(v.unit)
            sources = [(i, o.name) for i in range(j) for o in specs[i].outputs
                       if _unit(o.unit) is None or unit is None or _unit(o.unit) == unit]
            if sources and rng.random() < 0.6:
                i, o = rng.choice(sources)
                chain.feeds[(spec.name, v.name)] = ("link", specs[i].name, o)
                lines.append(f"    {specs[i].name}.{o} -> {spec.name}.{v.name}")
                continue
            reuse = [c for c, u in in_units.items() if u == unit]
            if reuse and rng.random() < 0.3:
                name = rng.choice(reuse)
            else:
                name = f"u{len(in_units)}"
                in_units[name] = unit
                chain_inputs[name] = []
            chain_inputs[name].append(f"{spec.name}.{v.name}")
            chain.feeds[(spec.name, v.name)] = ("input", name)
    chain.inputs = list(chain_inputs)
    out_lines = []
    for j, spec in enumerate(specs):
        for o in spec.outputs:
            if j == n - 1 or rng.random() < 0.3:
                name = f"r{len(chain.outputs)}"
                chain.outputs.append((name, spec.name, o.name))
                out_lines.append(f"    {spec.name}.{o.name} -> output {name}")
    head = [f"    input {c} -> {', '.join(t)}" for c, t in chain_inputs.items()]
    body = head + lines + out_lines
    rng.shuffle(body)  # statements may come in any order
    parts: list[str] = []
    for i, (spec, text) in enumerate(zip(specs, texts)):
        if i in imported:
            fname = f"{spec.name}.fz"
            chain.files[fname] = text
            parts.append(f'import "{fname}" as {spec.name}\n')
        else:
            parts.append(text)
    rng.shuffle(parts)  # sections and imports in any order
    parts.append("chain c {\n" + "\n".join(body) + "\n}\n")
    chain.text = "\n".join(parts)
    return chain
