"""One hash in both halves of a generated ``.h``/``.c`` pair, checked by the C preprocessor.

The two files are written atomically one after the other (``fuzzydsl.atomic.write_files``); a
compile killed between the two renames, or a copy of only one file, would pair a header with a
source of another run, and the C compiler would build it (usually: the declarations seldom
change) into a controller that computes something else. So ``stamp`` puts the same hash of the
pair's contents into the header, as a macro next to its include guard, and into the source, as a
check right after it includes the header::

    #define FZ_FUZZY_PI_H_PAIR 0x1a2b3c4d                              (fuzzy_pi.h)
    #if !defined(FZ_FUZZY_PI_H_PAIR) || FZ_FUZZY_PI_H_PAIR != 0x1a2b3c4d  (fuzzy_pi.c)
    #error "fuzzy_pi.h does not belong to fuzzy_pi.c: ... run fuzzyc compile again"
    #endif

A mismatched pair then stops at compile time with that message instead of linking.
"""

from __future__ import annotations

import hashlib
import re


def _guard(header: str) -> re.Match[str]:
    m = re.search(r"^#ifndef ([A-Za-z_][A-Za-z0-9_]*)\n#define \1\n", header, re.M)
    if m is None:
        raise ValueError("the generated header has no include guard")
    return m


def stamp(files: dict[str, str]) -> dict[str, str]:
    """The ``{"<sys>.h": ..., "<sys>.c": ...}`` pair with its hash in both halves."""
    (h_name, header), = ((n, t) for n, t in files.items() if n.endswith(".h"))
    (c_name, source), = ((n, t) for n, t in files.items() if n.endswith(".c"))
    digest = hashlib.sha256((header + "\0" + source).encode("utf-8")).hexdigest()[:8]
    g = _guard(header)
    macro = f"{g.group(1)}_PAIR"
    header = (header[:g.end()] + f"#define {macro} 0x{digest} /* this .h with its .c, see "
              f"{c_name} */\n" + header[g.end():])
    include = f'#include "{h_name}"\n'
    at = source.find(include)
    if at < 0:
        raise ValueError(f"the generated source does not include {h_name}")
    at += len(include)
    check = (f"#if !defined({macro}) || {macro} != 0x{digest}\n"
             f'#error "{h_name} does not belong to {c_name} (one file of another fuzzyc compile, '
             'or a compile interrupted between the two files): run fuzzyc compile again"\n'
             "#endif\n")
    source = source[:at] + check + source[at:]
    return {h_name: header, c_name: source}


def matches(header: str, source: str) -> bool:
    """True when ``source`` checks for the hash that ``header`` defines."""
    m = re.search(r"^#define ([A-Za-z_][A-Za-z0-9_]*_PAIR) (0x[0-9a-f]+)", header, re.M)
    return m is not None and f"{m.group(1)} != {m.group(2)}\n" in source
