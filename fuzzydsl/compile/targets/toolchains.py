"""The cross toolchains the generated C is built with (Debian packages, installed by ``.ci/run``).

``TARGETS`` names each machine, its compiler and flags. ``missing(target)`` says why a target
cannot be built here (a tool not on PATH), or None; tests skip with that reason.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass

WARNINGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")


@dataclass(frozen=True)
class Target:
    name: str
    cc: str
    flags: tuple[str, ...]
    size: str  # the binutils size tool
    package: str  # the Debian package that brings the compiler
    runner: tuple[str, ...] = ()  # how to run a linked program (QEMU user mode), if at all

    def tools(self) -> tuple[str, ...]:
        return (self.cc, self.size) + self.runner[:1]


TARGETS: dict[str, Target] = {
    "cortex-m0": Target("cortex-m0", "arm-none-eabi-gcc",
                        ("-mcpu=cortex-m0", "-mthumb", "-mfloat-abi=soft", "-Os"),
                        "arm-none-eabi-size", "gcc-arm-none-eabi"),
    "cortex-m4f": Target("cortex-m4f", "arm-none-eabi-gcc",
                         ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard",
                          "-mfpu=fpv4-sp-d16", "-Os"),
                         "arm-none-eabi-size", "gcc-arm-none-eabi"),
    "armhf": Target("armhf", "arm-linux-gnueabihf-gcc", ("-O2", "-static"),
                    "arm-linux-gnueabihf-size", "gcc-arm-linux-gnueabihf",
                    ("qemu-arm", "-L", "/usr/arm-linux-gnueabihf")),
    "atmega328p": Target("atmega328p", "avr-gcc", ("-mmcu=atmega328p", "-Os"), "avr-size",
                         "gcc-avr"),
}


def missing(target: str) -> str | None:
    """Why ``target`` cannot be built (and run) on this machine, or None."""
    t = TARGETS[target]
    absent = [tool for tool in t.tools() if shutil.which(tool) is None]
    if absent:
        return (f"{', '.join(absent)} not found (Debian: apt-get install {t.package}"
                f"{' qemu-user' if t.runner else ''}; .ci/run installs it)")
    return None
