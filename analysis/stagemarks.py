"""The paper's stages as vertical lines on a figure whose x axis is the step (``stages_*.png``).

Stages that fall on the same step -- or so close that their lines would share
a pixel column -- are drawn as interleaved dashes, one colour per stage, each
stage's dashes in the others' gaps, so that every stage shows; a stage alone is
a solid line.  The legend names each stage with its step.
"""

from __future__ import annotations

from dataclasses import dataclass

from .stages import Stages

__all__ = ["Mark", "STAGE_STYLE", "stage_marks", "mark_stages"]

#: (name, colour) of the paper's three stages, in order
STAGE_STYLE = (("stage 1", "g"), ("stage 2", "r"), ("stage 3", "b"))


@dataclass(frozen=True)
class Mark:
    """One stage's line: at ``step``, with its legend ``label``, colour and Matplotlib linestyle."""

    step: int
    label: str
    colour: str
    linestyle: str | tuple[float, tuple[float, float]]
    linewidth: float


def stage_marks(stages: Stages, span: float, close: float = 0.01, dash: float = 4.0) -> list[Mark]:
    """The lines of the reached stages, in stage order.

    Parameters
    ----------
    stages : Stages
        The detected stages; a stage that is ``None`` (not reached) gets no line.
    span : float
        The x axis's extent, steps.
    close : float
        Stages whose steps differ by at most ``close * span`` (one after the
        other) share one place and are drawn with interleaved dashes.
    dash : float
        Length of one dash, in line widths.
    """
    reached = [(at, i) for i, at in enumerate((stages.null_angle, stages.bang_bang, stages.stage3)) if at is not None]
    groups: list[list[tuple[int, int]]] = []
    for at, i in sorted(reached):
        if groups and at - groups[-1][-1][0] <= close * span:
            groups[-1].append((at, i))
        else:
            groups.append([(at, i)])
    marks = []
    for group in groups:
        k = len(group)
        for j, (at, i) in enumerate(group):
            name, colour = STAGE_STYLE[i]
            style = "-" if k == 1 else (j * dash, (dash, (k - 1) * dash))
            marks.append((i, Mark(int(at), f"{name} (step {at})", colour, style, 1.0 if k == 1 else 1.5)))
    return [m for _, m in sorted(marks, key=lambda im: im[0])]


def mark_stages(ax, stages: Stages) -> list[Mark]:
    """Draw the reached stages on ``ax`` (after its data, whose x range sets which stages coincide)."""
    lo, hi = ax.get_xlim()
    steps = [s for s in (stages.null_angle, stages.bang_bang, stages.stage3) if s is not None]
    span = max([hi, *steps]) - min([lo, *steps])
    marks = stage_marks(stages, span)
    for m in marks:
        ax.axvline(m.step, color=m.colour, ls=m.linestyle, lw=m.linewidth, label=m.label)
    return marks
