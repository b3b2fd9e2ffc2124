"""A ``noqa`` comment names a rule code that does not exist.

## What it does
Reports each code in a ``# noqa: ...`` or ``# fuzzyc: noqa: ...`` comment that is neither a rule
code nor the prefix of one (``FZ2``, ``FZ21`` and ``FZ211`` are prefixes; ``FZ299`` is not).

## Why it matters
A misspelt code suppresses nothing: the finding it was meant for is still reported, or, worse,
the comment was copied from elsewhere and hides a mistake in what it claims.

## Example
```
e is NB and ed is NB   # noqa: FZ2111 deliberate gap
```

## How to fix
Use the code the finding printed (`fuzzyc lint --explain CODE` describes it), or remove the
comment.
"""

from ..registry import declare

declare("FZ105", "unknown-noqa-code", "error", __name__)
