"""An independent, exact reference evaluator for ``.fz`` systems (see ``evaluate``)."""

from .evaluate import OutOfRange, Reference, Result, Value

__all__ = ["OutOfRange", "Reference", "Result", "Value"]
