"""Decision time of the learner at 10^3, 10^4 and 10^5 stored situations:
coarse-to-fine search over nested quantization levels vs a flat scan.

Sec. II-B(2)(a): "searching a nested multiresolutional structure reduces
search time".  Both sides answer the same question for a percept: the best
usable schema for the deepest known class of situations around it
(:class:`astrobaby.controller.situations.NestedIndex`) or for the nearest stored
situation (:class:`astrobaby.controller.situations.FlatIndex`); the typical-action
search the learner decides with (:class:`astrobaby.controller.typical.TypicalActions`)
is timed too.  Situations are random 6-dimensional cells (3 channels and their
context), as the beacon scenario's actuator level has.

Run: ``python benchmarks/learner_decision.py [--queries 2000] [--flat-queries 50] [--rounds 5]``.

The three sizes are built first, then each search is timed over the same queries ``--rounds`` times, the
sizes in turn, the best round of each kept: a search takes about a microsecond, so a round of 2000 is a few
milliseconds, which one wake-up of another process, or a slower minute of a shared machine, can double.
"""

from __future__ import annotations

import argparse
import time
from functools import partial

import numpy as np

from astrobaby.controller.situations import FlatIndex, NestedIndex
from astrobaby.controller.typical import TypicalActions


class Stored:
    __slots__ = ("key", "score", "usable", "killed")

    def __init__(self, key, score):
        self.key, self.score, self.usable, self.killed = key, score, True, False


def build(n: int, rng: np.random.Generator, spread: int):
    keys = [tuple(k) for k in rng.integers(-spread, spread, size=(n, 6)).tolist()]
    nested, flat = NestedIndex(scales=4, min_depth=1), FlatIndex()
    typical = TypicalActions(channels=4, levels=5, scales=4, min_depth=1, min_evidence=1)
    for key in keys:
        s = Stored(key, float(rng.normal()))
        nested.add(s)
        flat.add(s)
        typical.add(key, rng.integers(0, 5, size=4), float(rng.normal()))
    typical.search(keys[0], 0.0)  # numba loads the compiled search once a process (0.3 s): not a query's cost
    return keys, nested, flat, typical


def per_query(fn, queries) -> float:
    """µs per query, over one pass of ``queries``."""
    t0 = time.perf_counter()
    for q in queries:
        fn(q)
    return (time.perf_counter() - t0) / len(queries) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--queries", type=int, default=2000)
    ap.add_argument("--flat-queries", type=int, default=50, help="queries for the (slow) flat scan")
    ap.add_argument(
        "--rounds", type=int, default=5, help="passes over the queries, sizes in turn, best kept (the flat scan: one)"
    )
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    sizes = (1_000, 10_000, 100_000)
    built = {}
    for n in sizes:
        keys, nested, flat, typical = build(n, rng, spread=40)
        built[n] = (nested, flat, typical, [keys[i] for i in rng.integers(0, n, size=args.queries)])
    best = {n: [float("inf")] * 2 for n in sizes}
    for _ in range(args.rounds):  # the sizes in turn, each round: each sees the machine as the others do
        for n in sizes:
            nested, _, typical, queries = built[n]
            t = (per_query(nested.search, queries), per_query(partial(typical.search, desired=0.0), queries))
            best[n] = [min(a, b) for a, b in zip(best[n], t)]
    print(f"{'stored':>8}  {'nested us':>10}  {'typical us':>10}  {'flat us':>10}  {'flat/nested':>11}")
    for n in sizes:
        _, flat, _, queries = built[n]
        t_flat = per_query(flat.search, queries[: args.flat_queries])
        t_nested, t_typical = best[n]
        print(f"{n:>8}  {t_nested:>10.2f}  {t_typical:>10.2f}  {t_flat:>10.1f}  {t_flat / t_nested:>11.0f}")
    print(f"nested search at 1e5 / at 1e3 = {best[sizes[-1]][0] / best[sizes[0]][0]:.2f} (target <= 2)")


if __name__ == "__main__":
    main()
