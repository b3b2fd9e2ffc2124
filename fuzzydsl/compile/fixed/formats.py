"""The integer formats of the fixed-point C and the conversions between them and real numbers.

Why these formats (all fit the 32-bit registers of a Cortex-M0 and the 16-bit words of an AVR):

* Input and output values are **codes** in ``int32_t`` from 0 to ``CODE_MAX`` = 65535 that
  map linearly onto the variable's universe: ``x = low + code * (high - low) / 65535``. Sixteen
  bits is what a 12-bit ADC (or a 16-bit one) delivers after one shift, and what a DAC or PWM
  register takes; codes outside 0..65535 are clamped (the universe's ends).
* Input **positions** are codes shifted left by ``POS_SHIFT`` = 14 (``int32_t``, at most
  2^30): the terms' breakpoints are rounded to this finer grid, so their rounding error is
  2^-15 of one input code (negligible next to the code itself).
* Degrees of membership, firing strengths and the aggregate are **Q16** (``int32_t``, 1.0 =
  ``MU_ONE`` = 65536, so 0..65536 needs 17 bits): the products of two degrees need a 64-bit
  intermediate (``uint64_t``, documented at each use), every other norm works in 32 bits.
* Output positions (where the aggregate is integrated) are **Q20** of the output range
  (``Y_ONE`` = 2^20 per range): the area and moment sums of the exact centroid stay below 2^59
  in ``uint64_t`` (pieces × 2^20 × 3·2^16 × 2^20 over a total width of 2^20).

No division operator at run time: the centroid's ``moment / area`` per output and, with
``implication = prod``, the crossing of two scaled terms have quotients below 2^21 (a Q20
position) and are 21 steps of shift-and-subtract (``fz_quot``: no libgcc 64-bit division, which
a Cortex-M0 would need even for 32 bits); every other ratio (a segment's slope, the inverse of
a slope, a table cell's width) is a reciprocal computed here.
"""

from __future__ import annotations

from typing import Any

import numpy as np

CODE_MAX = 65535
POS_SHIFT = 14
POS_MAX = CODE_MAX << POS_SHIFT
MU_BITS = 16
MU_ONE = 1 << MU_BITS
Y_BITS = 20
Y_ONE = 1 << Y_BITS
SLOPE_SHIFT = 32  # μ = lo + (distance * slope) >> 32: slopes as uint64 reciprocals
KINK_SHIFT = 16  # y = u + (level * inverse slope) >> 16
T_SHIFT = 32  # lookup-table cell fraction: (distance * reciprocal) >> 32 is Q16


def code_of(x: Any, low: float, high: float) -> Any:
    """The real-valued code of x (the integer code is its rounding)."""
    return (x - low) / (high - low) * CODE_MAX


def value_of(code: Any, low: float, high: float) -> Any:
    """The real value of a code (what the engine is evaluated at when checking the C), kept
    inside [low, high] against the rounding of the last code."""
    return np.clip(low + np.asarray(code, dtype=float) * ((high - low) / CODE_MAX), low, high)


def position(x: float, low: float, high: float) -> int:
    """x as an input position (code << POS_SHIFT), rounded and kept inside the universe."""
    p = round((x - low) / (high - low) * CODE_MAX * (1 << POS_SHIFT))
    return max(0, min(POS_MAX, p))


def y_position(y: float, low: float, high: float) -> int:
    """y as an output position (Q20 of the range), rounded and kept inside the universe."""
    p = round((y - low) / (high - low) * Y_ONE)
    return max(0, min(Y_ONE, p))


def q16(mu: float) -> int:
    """A degree in [0, 1] as Q16."""
    return max(0, min(MU_ONE, round(mu * MU_ONE)))


def slope_reciprocal(d_mu: int, d_pos: int) -> int:
    """|d_mu| * 2^32 / d_pos rounded: μ advances by (distance * this) >> 32 per position."""
    return 0 if d_pos <= 0 else (abs(d_mu) * (1 << SLOPE_SHIFT) + d_pos // 2) // d_pos
