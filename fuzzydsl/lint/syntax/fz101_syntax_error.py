"""The text does not follow the grammar of the .fz language.

## What it does
Reports the parser's syntax errors (an unexpected token or character, an unclosed brace, a table
row that ends early) as a diagnostic, at the token where the parser gave up.

## Why it matters
Nothing else can be checked until the file parses: the linter stops at the first syntax error of
a file and exits with status 1 (a bad file; an unreadable one is 2).

## Example
```
input e [-1, 1 {        # missing ']'
```

## How to fix
Follow the message: it says what the parser expected at that place.
"""

from ..registry import declare

declare("FZ101", "syntax-error", "error", __name__)
