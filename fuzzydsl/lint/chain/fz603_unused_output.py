"""A system's output that the chain never reads.

## What it does
Reports an output of a chain's system that feeds no input and is no output of the chain.

## Why it matters
The system computes it on every call for nothing, or a connection is missing. An info.

## Example
```
chain c { input e -> tuner.e   tuner.dKp -> output kp }   # tuner.dKi is computed, never read
```

## How to fix
Connect it (`tuner.dKi -> pi.ki` or `tuner.dKi -> output ki`), or ignore with `# noqa: FZ603`.
"""

from __future__ import annotations

from typing import Any, Iterator

from ..diagnostic import Diagnostic
from ..registry import declare

declare("FZ603", "chain-unused-output", "info", __name__)


def find(chain: Any) -> Iterator[Diagnostic]:
    read = {(link.source.system, link.source.variable) for link in chain.links}
    read |= {(o.source.system, o.source.variable) for o in chain.outputs}
    for m in chain.members:
        for v in m.system.outputs:
            if (m.name, v.name) not in read:
                yield Diagnostic("FZ603", "info", f"the chain never reads output "
                                 f"{m.name}.{v.name}", chain.name_span, chain.path,
                                 fix=f"connect it ({m.name}.{v.name} -> output {v.name}) or "
                                 "remove it", name="chain-unused-output")
