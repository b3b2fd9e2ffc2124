"""Flash, RAM and stack of a generated ``.h``/``.c`` pair on a microcontroller, and a cycle proxy.

Flash and RAM are differences of two linked images built with the target's ``-Os`` flags,
``-ffunction-sections -fdata-sections -Wl,--gc-sections`` and newlib's ``nosys.specs``: a
``main`` that calls ``fz_<sys>_eval`` once, and the same ``main`` without the call. So the
figures hold everything the controller pulls in (its tables, the libgcc helpers for 64-bit
multiplication and division, soft-float and libm for the float C) and nothing of the C runtime.
Flash = text + rodata (+ data's initial values), RAM = data + bss.

Stack: the deepest call path from ``fz_<sys>_eval`` in GCC's ``-fcallgraph-info=su`` graph,
summing each function's ``-fstack-usage`` frame. The libgcc and libm helpers it calls
(``__aeabi_lmul``, soft-float, ``expf`` ...) have no frame in that graph: theirs are read from the
linked image's disassembly (every ``push``/``vpush``/``sub sp`` of the function's body, and the
functions it calls with ``bl``), an upper estimate since a body's pushes are all counted.

Cycle proxy (``instructions``): instructions executed per evaluation of the armhf build under
``qemu-arm -singlestep -d exec,nochain`` (every executed instruction is logged once), as the
difference of K evaluations and none, divided by K. It is a Cortex-A instruction count, not
M0 cycles; it ranks the variants.
"""

from __future__ import annotations

import re
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

from .toolchains import TARGETS, WARNINGS

LINK = ("-ffunction-sections", "-fdata-sections", "-Wl,--gc-sections", "--specs=nosys.specs")


@dataclass(frozen=True)
class Size:
    target: str
    flash: int
    ram: int
    stack: int

    def row(self) -> str:
        return f"{self.target}: flash {self.flash} B, RAM {self.ram} B, stack {self.stack} B"


def _main(sys_c: str, call: bool) -> str:
    # both images keep the caller's in/out structs, so the RAM difference is the library's own
    keep = ("sink = (unsigned char)(*(volatile const unsigned char *)&in"
            " + *(volatile const unsigned char *)&out);")
    body = f"fz_{sys_c}_eval(&in, &out);\n    {keep}" if call else keep
    return f"""#include "{sys_c}.h"
volatile unsigned char sink;
fz_{sys_c}_in in;
fz_{sys_c}_out out;
int main(void)
{{
    {body}
    return 0;
}}
"""


def _sections(size_tool: str, elf: Path) -> dict[str, int]:
    out = subprocess.run([size_tool, "-A", str(elf)], capture_output=True, text=True,
                         check=True).stdout
    found: dict[str, int] = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            found[parts[0]] = int(parts[1])
    return found


def _flash_ram(sec: Mapping[str, int]) -> tuple[int, int]:
    flash = sum(v for k, v in sec.items()
                if k in (".text", ".rodata", ".data", ".ARM.exidx", ".init", ".fini"))
    ram = sec.get(".data", 0) + sec.get(".bss", 0)
    return flash, ram


_FN = re.compile(r"^[0-9a-f]+ <([^>]+)>:$")
_REGS = re.compile(r"\{([^}]*)\}")
_BL = re.compile(r"\bblx?\s+[0-9a-f]+ <([^>+]+)>")
_SUB_SP = re.compile(r"\bsub(?:\.w)?\s+sp,\s*(?:sp,\s*)?#(\d+)")
_PRE_SP = re.compile(r"\[sp,\s*#-(\d+)\]!")


def _count_regs(text: str, width: int) -> int:
    n = 0
    for part in text.split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            n += int(b[1:]) - int(a[1:]) + 1
        elif part:
            n += 1
    return n * width


def helper_frames(objdump: str, elf: Path) -> tuple[dict[str, int], dict[str, set[str]]]:
    """Frame size and callees of every function of a linked image, from its disassembly."""
    out = subprocess.run([objdump, "-d", str(elf)], capture_output=True, text=True,
                         check=True).stdout
    frames: dict[str, int] = {}
    calls: dict[str, set[str]] = {}
    fn = None
    for line in out.splitlines():
        m = _FN.match(line)
        if m:
            fn = m.group(1)
            frames[fn], calls[fn] = 0, set()
            continue
        if fn is None or "\t" not in line:
            continue
        ins = line.split("\t", 2)[-1]
        op = ins.split()[0] if ins.split() else ""
        if op.startswith(("push", "stmdb", "vpush")):
            r = _REGS.search(ins)
            if r:
                frames[fn] += _count_regs(r.group(1), 8 if "d" in r.group(1).split(",")[0]
                                          and op.startswith("vpush") else 4)
        elif (m2 := _SUB_SP.search(ins)) is not None:
            frames[fn] += int(m2.group(1))
        elif (m3 := _PRE_SP.search(ins)) is not None:
            frames[fn] += int(m3.group(1))
        b = _BL.search(ins)
        if b and b.group(1) != fn:
            calls[fn].add(b.group(1))
    return frames, calls


def _stack(ci_files: list[Path], root: str,
           helpers: tuple[dict[str, int], dict[str, set[str]]] = ({}, {})) -> int:
    frames: dict[str, int] = {}
    edges: dict[str, set[str]] = {}
    for ci in ci_files:
        text = ci.read_text()
        for m in re.finditer(r'node: \{ title: "([^"]+)" label: "[^"]*?\\n[^"]*?(\d+) bytes', text):
            frames[m.group(1)] = int(m.group(2))
        for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
            edges.setdefault(m.group(1), set()).add(m.group(2))

    for name, size in helpers[0].items():  # functions outside the .ci graph: libgcc, libm
        if name not in frames and not any(k.endswith(":" + name) for k in frames):
            frames[name] = size
            edges.setdefault(name, set()).update(helpers[1].get(name, set()))

    def depth(f: str, seen: frozenset[str]) -> int:
        if f in seen:
            return 0  # no recursion in the generated C; guard anyway
        return frames.get(f, 0) + max((depth(g, seen | {f}) for g in edges.get(f, ())),
                                      default=0)

    return depth(root, frozenset())


def measure(files: Mapping[str, str], target: str) -> Size:
    """Build the pair for ``target`` (see the module docstring) and measure it."""
    t = TARGETS[target]
    sys_c = next(n for n in files if n.endswith(".h")).removesuffix(".h")
    with tempfile.TemporaryDirectory(prefix="fz-size-") as tmp:
        d = Path(tmp)
        for name, text in files.items():
            (d / name).write_text(text)
        images = {}
        for call in (True, False):
            (d / "main.c").write_text(_main(sys_c, call))
            elf = d / f"{'with' if call else 'base'}.elf"
            extra = ("-fstack-usage", f"-fcallgraph-info=su") if call else ()
            res = subprocess.run([t.cc, *WARNINGS, *t.flags, *LINK, *extra, "-o", str(elf),
                                  "main.c", f"{sys_c}.c", "-lm"], cwd=d, capture_output=True,
                                 text=True)
            if res.returncode != 0:
                raise RuntimeError(f"{t.cc} ({target}) failed:\n{res.stderr}")
            images[call] = _flash_ram(_sections(t.size, elf))
        objdump = t.size.removesuffix("size") + "objdump"
        stack = _stack(sorted(d.glob("*.ci")), f"fz_{sys_c}_eval",
                       helper_frames(objdump, d / "with.elf"))
    (f1, r1), (f0, r0) = images[True], images[False]
    return Size(target, f1 - f0, r1 - r0, stack)


def instructions(files: Mapping[str, str], fields: list[str], count: int = 50) -> float:
    """Instructions executed per evaluation on armhf under QEMU (the cycle proxy).

    ``fields`` has one C expression per input field, ``in.<field> = ...`` of ``r``, a
    pseudo-random integer 0..65535."""
    sets = "\n        ".join(f"seed = seed * 1103515245ul + 12345ul; r = (seed >> 8) & 65535ul; {f}"
                             for f in fields)
    t = TARGETS["armhf"]
    sys_c = next(n for n in files if n.endswith(".h")).removesuffix(".h")
    bench = f"""#include <stdlib.h>
#include <string.h>
#include "{sys_c}.h"
volatile unsigned char sink;
int main(int argc, char **argv)
{{
    long k, n = argc > 1 ? atol(argv[1]) : 0;
    unsigned long seed = 12345, r;
    fz_{sys_c}_in in;
    fz_{sys_c}_out out;
    memset(&in, 0, sizeof in);
    for (k = 0; k < n; ++k) {{
        {sets}
        fz_{sys_c}_eval(&in, &out);
        sink = *(volatile const unsigned char *)&out;
    }}
    return 0;
}}
"""
    with tempfile.TemporaryDirectory(prefix="fz-insn-") as tmp:
        d = Path(tmp)
        for name, text in files.items():
            (d / name).write_text(text)
        (d / "bench.c").write_text(bench)
        subprocess.run([t.cc, *WARNINGS, *t.flags, "-o", "bench", "bench.c", f"{sys_c}.c",
                        "-lm"], cwd=d, check=True, capture_output=True)

        def executed(n: int) -> int:
            log = d / f"log{n}"
            subprocess.run([*t.runner, "-singlestep", "-d", "exec,nochain", "-D", str(log),
                            str(d / "bench"), str(n)], check=True, capture_output=True)
            with open(log, "rb") as fh:
                return sum(chunk.count(b"Trace ") for chunk in iter(lambda: fh.read(1 << 20),
                                                                     b""))

        return (executed(count) - executed(0)) / count
