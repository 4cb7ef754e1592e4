"""Points from a diagnosis: the partial credit of an exercise or of a key's item.

A grade follows the checker's diagnosis. Full points for a correct answer (in any
equivalent form); where the instructor allows it, a fraction for a wrong answer whose
every diagnosed mistake is of a kind listed in ``partial`` (the product of their
fractions: two wrong factors at 0.5 each give a quarter); nothing otherwise.

In a notebook's autograder test cell :func:`award` prints the feedback and returns the
points as the cell's value, which nbgrader reads as the cell's (partial) grade:

>>> from derivation.check.exercises import check_expression
>>> award(check_expression("b_1/2 * phi_1'", "b_1 * phi_1'", name="dE_D/dphi_1'"),
...       points=2, partial={"factor": 0.5})  # doctest: +ELLIPSIS
✗ dE_D/dphi_1': not yet...
1.0
>>> credit(False, ("factor", "sign"), {"factor": 0.5})
0.0
"""

from __future__ import annotations

import math

__all__ = ["credit", "award"]


def credit(correct: bool, kinds, partial: dict | None = None) -> float:
    """The fraction of the points (0..1) that a verdict earns (see the module docstring)."""
    if correct:
        return 1.0
    kinds = tuple(kinds)
    partial = partial or {}
    if not kinds or any(kind not in partial for kind in kinds):
        return 0.0
    fraction = math.prod(float(partial[kind]) for kind in kinds)
    return min(max(fraction, 0.0), 1.0)


def award(*feedback, points: float, partial: dict | None = None) -> float | None:
    """Print each feedback and return the points they earn together (each an equal share).

    ``feedback`` are the :class:`~derivation.check.exercises.Feedback` of one exercise
    (or one list of them). None while the expected values are withheld (the student
    edition), so that the cell shows no score.
    """
    if len(feedback) == 1 and isinstance(feedback[0], (list, tuple)):
        feedback = tuple(feedback[0])
    if not feedback or not points > 0:
        raise ValueError("award: give at least one feedback and points > 0")
    for one in feedback:
        print(one)
    if any("withheld" in one.kinds for one in feedback):
        return None
    share = sum(credit(one.correct, one.kinds, partial) for one in feedback) / len(feedback)
    return round(points * share, 4)
