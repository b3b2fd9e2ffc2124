"""MATLAB FIS trees (``fistree``) to and from chains, as far as files can carry them.

MATLAB keeps a FIS tree as separate FIS objects plus connections made in code
(``fistree(fis, connections)``); only the FIS objects have a file format (``.fis``). So:

* **Export** (``fuzzyc convert CHAIN.fz DIR/``): a folder with one ``<member>.fis`` per system
  (``fuzzydsl.interop.fis``, the FIS named as the member, as fistree's connection strings need),
  ``<chain>.m`` — the MATLAB code that reads them and builds the tree (output-to-input
  connections, input-to-input ones for a chain input that feeds several systems, the tree's
  outputs) — and ``<chain>.fz``, a chain file that imports the ``.fis`` files, so the folder
  reads back into fuzzydsl as it is. What a ``.fis`` cannot carry exactly is a loss per member,
  refused without ``--allow-lossy`` as for one system.
* **Import**: ``import "tuner.fis" as tuner`` in a chain file reads MATLAB's files directly; the
  connections are written in the chain block. MATLAB's ``.m`` code is not read (it is a program,
  not a format), nor a ``.mat`` file (binary MATLAB objects): fuzzyc says so.
"""

from __future__ import annotations

from ..interop.common import Loss
from ..interop.fis.write import dumps
from .model import Chain
from .printer import INDENT, chain_header

__all__ = ["export_fistree"]


def export_fistree(chain: Chain) -> tuple[dict[str, str], list[tuple[str, Loss]]]:
    """(file name → text, (member, loss) for each thing a member's .fis does not carry)."""
    files: dict[str, str] = {}
    losses: list[tuple[str, Loss]] = []
    for m in chain.members:
        exported = dumps(m.system.model_copy(update={"name": m.name}))
        files[f"{m.name}.fis"] = exported.text
        losses.extend((m.name, loss) for loss in exported.losses)
    files[f"{chain.name}.m"] = _matlab(chain)
    files[f"{chain.name}.fz"] = _reimport(chain)
    return files, losses


def _matlab(chain: Chain) -> str:
    rows = [f'    "{link.source.system}/{link.source.variable}" "{t.system}/{t.variable}"'
            for link in chain.links for t in link.targets]
    for ci in chain.inputs:  # one value into several systems: fistree's input-to-input rows
        first = ci.targets[0]
        rows += [f'    "{first.system}/{first.variable}" "{t.system}/{t.variable}"'
                 for t in ci.targets[1:]]
    names = " ".join(m.name for m in chain.members)
    lines = [f"% chain {chain.name} as a MATLAB FIS tree, written by fuzzyc (fuzzydsl.chain.fis)",
             "% needs Fuzzy Logic Toolbox R2019a or later (fistree); run it in this folder", ""]
    lines += [f'{m.name} = readfis("{m.name}.fis");' for m in chain.members]
    lines += ["", "connections = ["] + rows + ["];"] if rows else ["", "connections = [];"]
    lines += [f"{chain.name} = fistree([{names}], connections);",
              f"{chain.name}.Outputs = ["
              + "; ".join(f'"{o.source.system}/{o.source.variable}"' for o in chain.outputs)
              + "];", "",
              "% the tree's inputs, as this chain names them (fistree orders them itself):"]
    lines += [f"%   {ci.name} = {ci.targets[0].system}/{ci.targets[0].variable}"
              for ci in chain.inputs]
    lines += ["% the tree's outputs, in the order above:"]
    lines += [f"%   {o.name} = {o.source.system}/{o.source.variable}" for o in chain.outputs]
    return "\n".join(lines) + "\n"


def _reimport(chain: Chain) -> str:
    lines = [f"# chain {chain.name} over the .fis files of this folder (written by fuzzyc "
             "convert)", ""]
    lines += [f'import "{m.name}.fis" as {m.name}' for m in chain.members]
    lines += ["", chain_header(chain.name, chain.doc)]
    lines += [f"{INDENT}input {i.name} -> " + ", ".join(map(str, i.targets)) for i in chain.inputs]
    lines += [f"{INDENT}{link.source} -> " + ", ".join(map(str, link.targets))
              for link in chain.links]
    lines += [f"{INDENT}{o.source} -> output {o.name}" for o in chain.outputs]
    return "\n".join(lines + ["}"]) + "\n"
