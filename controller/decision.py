"""The decision step: task decomposition over the chain of levels, and the bootstrap.

Sec. II-B(2)(c), *Task decomposition*: "actions of a lower resolution level can
be decomposed into sub-tasks that are goals for higher levels of resolution" --
deciding descends the chain of levels (:mod:`~astrobaby.controller.levels`),
each level commanding the actuator channels it knows a rule for.  With
``decomposition.mode`` ``string``, a plan is "a string of subgoals ... to be
reached before the final goal is achieved" (Sec. II-B(1)), pursued one at a time
(``parallel``: all at once, each on its own channels).

Sec. III, the bootstrap: "IF <no rule for this situation> THEN <give random
signal to actuators>" (:class:`RandomSignal`) -- what no level commands gets it.

The policy (:meth:`Decision.decide`) is chosen once, when the
:class:`Decision` is made.  It sees numbers only: commands are columns of the
action set's grid (per channel, the values a command can take).
"""

from __future__ import annotations

import numpy as np

from .doublets import Doublets
from .levels import Level

__all__ = ["Decision", "RandomSignal", "sub_goal_levels", "pursuing"]


def sub_goal_levels(chain: list[Level]) -> list[Level]:
    """The levels that pursue a passed goal ("make f = c"), coarsest first (stage 3's levels, which act
    in a bang-bang level's band, are not among them)."""
    return [lv for lv in chain if lv.plan is None and lv.goal.features and lv.within is None]


def pursuing(
    chain: list[Level], percept: np.ndarray, context: np.ndarray, sequence: bool, met_fraction: float
) -> Level | None:
    """The level whose goal is being pursued: the actuator level (the chain's last), or -- with
    ``sequence`` -- the first level of the string of sub-goals (Sec. II-B(1): "action is a string
    of subgoals ... to be reached before the final goal is achieved") whose sub-goal is not met
    (within ``met_fraction`` of its band) yet; None when every one is met.  The learner passes
    ``decomposition.sequence`` (``decomposition.mode`` ``string`` or ``parallel``) and
    ``decomposition.met_fraction``."""
    if not sequence:
        return chain[-1]
    for lv in sub_goal_levels(chain):
        if not lv.goal.met(percept, context, met_fraction):
            return lv
    return None


class RandomSignal:
    """The bootstrap's random signal (Sec. III): a random command to the actuators, held for
    ``hold`` steps (``bootstrap.explore`` and ``bootstrap.hold``).

    Parameters
    ----------
    grid : ndarray, shape (channels, levels)
        The values each actuator channel's command can take.
    rng : numpy.random.Generator
        The learner's own generator.
    explore : {"all", "one", "doublet"}
        Every channel a random column; one channel at a time, the others at mid-range; or one
        at a time as a doublet -- a random command, then its mirror about mid-range.
    hold : int
        Steps a drawn command is held.
    """

    #: draws of every channel taken from the generator at once (``explore`` ``all``): one call in
    #: place of one per draw, the same numbers in the same order (the generator fills an array of
    #: bounded integers one element after the other)
    BLOCK = 256

    def __init__(self, grid: np.ndarray, rng: np.random.Generator, explore: str, hold: int):
        self.grid, self.rng, self.explore, self.hold = grid, rng, explore, hold
        self._held = grid[:, grid.shape[1] // 2].copy()
        self._block: np.ndarray | None = None  # commands drawn ahead, a row per draw
        self._block_state: dict | None = None  # the generator's state before they were drawn
        self._used = 0  # rows of the block given
        self.restart()

    @property
    def state(self) -> dict:
        """The generator's state as if each draw had been taken when given (the draws ahead are
        not counted): what the knowledge base keeps, so that a resumed signal goes on exactly."""
        if self._block is None:
            return self.rng.bit_generator.state
        again = np.random.Generator(type(self.rng.bit_generator)())
        again.bit_generator.state = self._block_state
        again.integers(0, self.grid.shape[1], size=(self._used, self.grid.shape[0]))
        return again.bit_generator.state

    @state.setter
    def state(self, value: dict) -> None:
        self.rng.bit_generator.state = value
        self._block = None

    def restart(self) -> None:
        """A new episode: the next call draws a new command (no doublet is completed)."""
        self._hold_left = 0
        self._mirror: tuple[int, int] | None = None

    def __call__(self) -> np.ndarray:
        """ "IF <no rule for this situation> THEN <give random signal to actuators>"."""
        if self._hold_left <= 0:
            m, levels = self.grid.shape
            if self._mirror is not None:  # the second half of a doublet: the mirrored command
                ch, col = self._mirror
                self._held = self.grid[:, levels // 2].copy()
                self._held[ch] = self.grid[ch, levels - 1 - col]
                self._mirror = None
            elif self.explore in ("one", "doublet"):  # one channel at a time, the others at mid-range
                self._held = self.grid[:, levels // 2].copy()
                ch, col = int(self.rng.integers(0, m)), int(self.rng.integers(0, levels))
                self._held[ch] = self.grid[ch, col]
                if self.explore == "doublet":
                    self._mirror = (ch, col)
            else:
                if self._block is None or self._used == len(self._block):
                    self._block_state = self.rng.bit_generator.state
                    cols = self.rng.integers(0, levels, size=(self.BLOCK, m))
                    self._block, self._used = self.grid[np.arange(m), cols], 0
                self._held = self._block[self._used]
                self._used += 1
            self._hold_left = self.hold
        self._hold_left -= 1
        return self._held.copy()


class Decision:
    """One decision per step, descending the chain of levels (task decomposition).

    After each decision, ``acted`` is the level whose rule or plan acted first
    (None: the random signal only), ``explored`` marks the channels that got the
    bootstrap's random signal and ``source`` holds, per channel, the id of the
    level that commanded it (-1: random).

    Parameters
    ----------
    grid : ndarray, shape (channels, levels)
        The action set.
    params : LearnerParams
        ``decomposition.mode`` chooses the policy (``goal``: one goal; ``string`` or
        ``parallel``: a string of sub-goals); ``decomposition.pursue_met``,
        ``decomposition.others``, ``decomposition.met_fraction``, ``bootstrap.per_level``,
        ``abduction.desired`` / ``decision.typical_desired`` tune it.
    perception : Perception
        The situation keys of the levels' typical actions.
    signal : RandomSignal
        The bootstrap.
    """

    def __init__(self, grid: np.ndarray, params, perception, signal: RandomSignal):
        self.grid, self.p, self.perception, self.signal = grid, params, perception, signal
        self._typical = (
            params.abduction.desired if params.decision.typical_desired is None else params.decision.typical_desired
        )
        m = grid.shape[0]
        # A decision works on plain lists (a command per channel, None while open): a handful of
        # numbers per step, where NumPy's per-call cost would dominate; the values are the grid's.
        self._grid = grid.tolist()
        self._mid = [grid.shape[1] // 2] * m
        self.acted: Level | None = None
        self.explored = np.ones(m, dtype=bool)
        self._explored: list[bool] = [True] * m
        self._source: list[float] = [-1.0] * m
        self._count = params.damping.form
        self._doublets = Doublets(self._grid) if params.damping.form and params.damping.doublets else None
        self._bounds = [(row[0], row[-1]) for row in self._grid]
        self._command_lists: dict[int, tuple[np.ndarray, list[bool]]] = {}  # by the array's id
        #: ``decide(chain, percept, context) -> action``, the policy chosen once
        self.decide = self._sequence if params.decomposition.sequence else self._decomposition

    def _commands(self, lv: Level) -> list[bool] | None:
        """``lv.commands`` as a list (None: every channel), converted once per array: a level's commanded
        channels are replaced by a new array, never changed in place."""
        c = lv.commands
        if c is None:
            return None
        known = self._command_lists.get(id(c))
        if known is None or known[0] is not c:  # (the array is held: its id is not taken by another)
            if len(self._command_lists) > 64:
                self._command_lists.clear()
            known = self._command_lists[id(c)] = (c, c.tolist())
        return known[1]

    def random(self) -> np.ndarray:
        """The bootstrap alone (no situation yet): the random signal to every channel."""
        action = self.signal()
        m = len(action)
        self.acted = None
        self.explored = np.ones(m, dtype=bool)
        self._source = [-1.0] * m
        return action

    @property
    def source(self) -> np.ndarray:
        """Per channel, the id of the level that commanded it in the last decision (-1: random)."""
        return np.array(self._source, dtype=float)

    def restart(self) -> None:
        """A new episode: nothing acted, the random signal draws anew."""
        self.acted = None
        self.signal.restart()
        if self._doublets is not None:
            self._doublets.restart()

    def _begin(self) -> tuple[list, list]:
        noise = self.signal().tolist()
        m = len(noise)
        if self._doublets is not None:
            self._doublets.begin()
        self.acted = None
        self._explored = [False] * m
        self._source = [-1.0] * m
        return [None] * m, noise

    def _decomposition(self, chain: list[Level], percept: np.ndarray, context: np.ndarray) -> np.ndarray:
        """Task decomposition, finest level first: each level commands the channels it knows.

        The actuator level pursues its sub-goal ("make f = c") with the typical
        actions of the situation; every coarser level then fills the channels
        still open -- with its plan's action while its sub-goal is met, else with
        its own typical actions; what no level knows gets the bootstrap's random
        signal.
        """
        action, noise = self._begin()
        actuator = chain[-1]
        for lv in reversed(chain):
            if None not in action:
                break
            if lv.plan is not None and lv.plan.met(percept, context):
                self._put(lv.plan.action.tolist(), action, lv.id)
                self.acted = self.acted or lv
                break
            self._fill(lv, action, percept, context)
            if self.p.bootstrap.per_level and lv is actuator and len(chain) > 1:
                self._bootstrap(lv, action, noise)
        return self._finish(action, noise)

    def _sequence(self, chain: list[Level], percept: np.ndarray, context: np.ndarray) -> np.ndarray:
        """The plan as a string of sub-goals: the first one not met is pursued by its level (with
        ``decomposition.mode`` ``parallel``: while one is not met, every sub-goal's level acts on its
        own channels).

        Once every sub-goal of a plan is met, its level serves its own goal: its
        typical actions in the channels it commands, then the plan's action (G
        of the good schemata, on the levels of the action set) in the others.
        What no level commands gets the bootstrap's random signal.
        """
        action, noise = self._begin()
        d = self.p.decomposition
        target = pursuing(chain, percept, context, d.sequence, d.met_fraction)
        if target is not None:
            if d.mode == "parallel":  # every sub-goal at once, each on its own channels
                for lv in sub_goal_levels(chain):
                    self._act(lv, action, percept, context, noise)
            else:
                self._act(target, action, percept, context, noise)
            if d.others != "random":
                self._quiet(chain, target, action)
        else:
            if d.pursue_met:  # at their own resolution the sub-goals are not met yet
                for lv in sub_goal_levels(chain):
                    self._act(lv, action, percept, context, noise)
            for lv in reversed(chain):
                if lv.plan is not None and lv.plan.met(percept, context):
                    self._act(lv, action, percept, context, noise)
                    self._put(self._nearest(lv.plan.action.tolist()), action, lv.id)
                    self.acted = self.acted or lv
                    break
        if target is None and not chain[0].goal.features and chain[0].plan is None:
            self._fill(chain[0], action, percept, context)  # no plan yet: the baby schemata
        return self._finish(action, noise)

    def _nearest(self, action: list[float]) -> list[float]:
        """Each channel's grid value nearest its command in ``action`` (the first of two as near, as
        :func:`~astrobaby.controller.interface.command_levels`), in plain floats."""
        out = []
        for row, a in zip(self._grid, action):
            best, gap = row[0], abs(row[0] - a)
            for v in row[1:]:
                d = abs(v - a)
                if d < gap:
                    best, gap = v, d
            out.append(best)
        return out

    def _put(self, commands: list[float], action: list, source: float) -> None:
        """``commands`` into the open channels of ``action``, from level ``source``."""
        src = self._source
        for ch, a in enumerate(action):
            if a is None:
                action[ch] = commands[ch]
                src[ch] = source

    def _finish(self, action: list, noise: list) -> np.ndarray:
        """What no level commands gets the bootstrap's random signal (noted in ``explored``)."""
        explored = self._explored
        for ch, a in enumerate(action):
            if a is None:
                action[ch] = noise[ch]
                explored[ch] = True
        self.explored = np.array(explored)
        return np.array(action)

    def _fill(self, lv: Level, action: list, percept: np.ndarray, context: np.ndarray) -> None:
        """The open channels of ``action`` that ``lv`` has a typical command for (and commands)."""
        commands = self._commands(lv)
        wanted = [ch for ch, a in enumerate(action) if a is None and (commands is None or commands[ch])]
        if not wanted:
            return
        key = self.perception.key(percept, context, lv.channels, lv.fine)
        best, _ = lv.typical.search(key, self._typical, wanted)
        grid, src, filled = self._grid, self._source, False
        for ch in wanted:
            b = best[ch]
            if b >= 0:
                action[ch] = grid[ch][b]
                src[ch] = lv.id
                filled = True
        if filled:
            self.acted = self.acted or lv

    def _act(self, lv: Level, action: list, percept: np.ndarray, context: np.ndarray, noise: list) -> None:
        """``lv``'s typical commands in the open channels; within ``decomposition.met_fraction`` of ``lv``'s
        band (its stage-3 level's goal's), in those it has no rule for, its stage-3 level's (``lv.hold``: the
        bang-bang level's objective, :mod:`~astrobaby.controller.damping`);
        where neither knows a rule, with ``damping.doublets``, the random signal as doublets
        (:mod:`~astrobaby.controller.doublets`);
        with ``bootstrap.per_level``, the bootstrap's random signal in those of its channels still open.
        With ``damping.form``, the commands of ``lv``'s rules are counted (``lv.bangbang``: all, and
        those at a bound)."""
        hold = lv.hold
        counted = self._count and hold is None and lv.commands is not None
        was_open = [a is None for a in action] if counted else None
        self._fill(lv, action, percept, context)
        if counted:
            self._tally(lv, action, was_open)
        if (
            hold is not None
            and lv.commands is not None
            and lv.goal.met(percept, context, self.p.decomposition.met_fraction)
        ):
            hold.commands = lv.commands
            self._fill(hold, action, percept, context)
            if self._doublets is not None:  # where neither knows a rule: the random signal as doublets
                for ch, c in enumerate(self._commands(lv)):
                    if c and action[ch] is None:
                        action[ch] = self._doublets(ch, noise[ch])
                        self._explored[ch] = True
        if self.p.bootstrap.per_level:
            self._bootstrap(lv, action, noise)

    def _tally(self, lv: Level, action: list, was_open: list) -> None:
        """Count the commands ``lv``'s rules just gave its channels, and those at a bound (stage 3's
        judgement of a bang-bang control, :mod:`~astrobaby.controller.damping`)."""
        counts, commands, src = lv.bangbang, self._commands(lv), self._source
        for ch, a in enumerate(action):
            if was_open[ch] and commands[ch] and a is not None and src[ch] == lv.id:
                counts[0] += 1
                if a in self._bounds[ch]:
                    counts[1] += 1

    def _bootstrap(self, lv: Level, action: list, noise: list) -> None:
        """The bootstrap at one level: "IF <no rule for this situation> THEN <random signal>" to the
        open channels ``lv`` commands -- so that a level with no rule where a coarser plan is met
        explores there instead of leaving its channels to the plan (which would never teach it)."""
        commands = self._commands(lv)
        explored = self._explored
        for ch, a in enumerate(action):
            if a is None and (commands is None or commands[ch]):
                action[ch] = noise[ch]
                explored[ch] = True

    def _quiet(self, chain: list[Level], target: Level, action: list) -> None:
        """While ``target`` works on its sub-goal, the open channels take, with
        ``decomposition.others`` ``quiet``, the quiet command of the goal the sub-goal serves
        (:meth:`TypicalActions.quiet`: the command that changed its goodness least), with ``mid`` the
        mid-range command -- the plan is "first make f = c", so the coarser goal is left undisturbed
        meanwhile."""
        coarse = chain[0]
        for lv in chain[: chain.index(target)]:
            if lv.plan is not None:
                coarse = lv
        q = self._mid if self.p.decomposition.others == "mid" else coarse.typical.quiet().tolist()
        grid, src = self._grid, self._source
        for ch, a in enumerate(action):
            if a is None and q[ch] >= 0:
                action[ch] = grid[ch][q[ch]]
                src[ch] = coarse.id
