"""C identifiers for .fz names, and text from a .fz file made safe for C comments and strings.

Mangling rule (applied to variable names, which become struct fields, and to the system name,
which becomes part of ``fz_<system>_eval``, ``fz_<system>_in`` and the file names):

1. Every character that cannot appear in a C identifier becomes ``_``; a name that starts with a
   digit gets a ``v`` in front (the .fz grammar allows neither, but importers might).
2. A name starting with ``_`` gets a ``v`` in front: ``_Foo`` → ``v_Foo`` (C reserves ``_X`` and
   ``__x`` everywhere and ``_x`` at file scope).
3. A name that is a C keyword (C89 to C23: ``int``, ``for``, ``auto``, ``restrict``, ``bool``,
   ``_Bool`` ...) or a macro of the C environment (``NAN``, ``INFINITY``, ``HUGE_VAL``, ``M_PI``,
   ``errno``, ``NULL``, ``EOF``, ``I``, ``linux`` ... see ``C_MACROS``) gets ``_`` appended:
   ``int`` → ``int_``.
4. A name longer than 48 characters keeps its first 39, then ``_`` and 8 hex digits of the
   sha256 of the whole name: C99 guarantees only 63 significant characters in an identifier
   (and ``fz_<system>_output_units`` adds 16 to the system's name), file names have a length
   limit, and very long lines make compilers stop tracking columns.
5. Collisions: names that needed no change keep their spelling; a changed name that meets a
   name already taken gets ``_2``, ``_3`` ... (the first free one), in declaration order.

Escaping: ``comment_text`` makes any text safe inside ``/* ... */`` (no ``*/`` or ``/*``, no two
``?`` in a row so no trigraph, no backslash-newline, no control or non-ASCII characters: those
are written as ``\\n``, ``\\t``, ``\\u00b0`` escapes); ``c_string`` makes a C string literal
(``"`` and ``\\`` escaped, ``?`` escaped where a trigraph could form, everything outside
printable ASCII as three-digit octal escapes of its UTF-8 bytes).
"""

from __future__ import annotations

import hashlib
import re
from typing import Iterable

MAX_IDENT = 48  # longest mangled name (rule 4)

C_KEYWORDS = frozenset("""
auto break case char const continue default do double else enum extern float for goto if
inline int long register restrict return short signed sizeof static struct switch typedef union
unsigned void volatile while _Bool _Complex _Imaginary _Alignas _Alignof _Atomic _Generic
_Noreturn _Static_assert _Thread_local alignas alignof bool constexpr false nullptr
static_assert thread_local true typeof typeof_unqual _BitInt _Decimal32 _Decimal64 _Decimal128
asm fortran
""".split())

# Object-like macros a C compilation may define: <math.h> (which the exact mode includes),
# <stddef.h>/<stdio.h>/<errno.h>/<stdbool.h>/<complex.h>, and GNU-mode predefined names.
C_MACROS = frozenset("""
NAN INFINITY HUGE_VAL HUGE_VALF HUGE_VALL FP_INFINITE FP_NAN FP_NORMAL FP_SUBNORMAL FP_ZERO
FP_FAST_FMA FP_FAST_FMAF FP_FAST_FMAL FP_ILOGB0 FP_ILOGBNAN MATH_ERRNO MATH_ERREXCEPT
math_errhandling FLT_EVAL_METHOD M_E M_LOG2E M_LOG10E M_LN2 M_LN10 M_PI M_PI_2 M_PI_4 M_1_PI
M_2_PI M_2_SQRTPI M_SQRT2 M_SQRT1_2 NULL EOF BUFSIZ errno stdin stdout stderr EDOM ERANGE
EILSEQ I complex imaginary assert offsetof linux unix i386
""".split())

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def mangle(name: str) -> str:
    """Rules 1-4 of the module docstring (collisions are ``unique_idents``'s business)."""
    s = re.sub(r"[^A-Za-z0-9_]", "_", name) or "v"
    if s[0].isdigit():
        s = "v" + s
    if s.startswith("_"):
        s = "v" + s
    if s in C_KEYWORDS or s in C_MACROS:
        s += "_"
    if len(s) > MAX_IDENT:
        s = s[:MAX_IDENT - 9] + "_" + hashlib.sha256(name.encode("utf-8")).hexdigest()[:8]
    return s


def unique_idents(names: Iterable[str]) -> list[str]:
    """One C identifier per name, in order (rule 5: unchanged names win, then _2, _3 ...)."""
    names = list(names)
    mangled = [mangle(n) for n in names]
    taken = {m for n, m in zip(names, mangled) if m == n}
    out = []
    for n, m in zip(names, mangled):
        if m == n:
            out.append(m)
            continue
        cand, k = m, 2
        while cand in taken:
            cand, k = f"{m}_{k}", k + 1
        taken.add(cand)
        out.append(cand)
    return out


def comment_text(text: object) -> str:
    """Any text as the inside of a one-line ``/* ... */`` comment (see the module docstring)."""
    out = []
    s = str(text)
    for i, ch in enumerate(s):
        o = ord(ch)
        if ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "?" and ((i + 1 < len(s) and s[i + 1] == "?") or (i > 0 and s[i - 1] == "?")):
            out.append("\\?")
        elif 32 <= o < 127:
            out.append(ch)
        elif o < 0x10000:
            out.append(f"\\u{o:04x}")
        else:
            out.append(f"\\U{o:08x}")
    r = "".join(out)
    while "*/" in r or "/*" in r:
        r = r.replace("*/", "*\\/").replace("/*", "/\\*")
    return r


def c_string(text: object) -> str:
    """A C string literal (quotes included) holding the UTF-8 bytes of ``text``."""
    out = ['"']
    data = str(text).encode("utf-8")
    for i, b in enumerate(data):
        ch = chr(b)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "?":
            out.append("\\?")  # never a trigraph, whatever follows
        elif 32 <= b < 127:
            out.append(ch)
        else:
            out.append(f"\\{b:03o}")
    out.append('"')
    return "".join(out)
