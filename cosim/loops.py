"""Algebraic loops: cycles of direct-feedthrough connections.

A connection ``B.u <- A.y`` is *direct* when ``A.y`` depends on A's inputs
within the same step (the FMI ``ModelStructure/Outputs`` dependency, our
:attr:`Variable.direct_feedthrough`).  A cycle of direct connections is an
algebraic loop: the values at a communication point must satisfy it.  Found by
Tarjan's strongly-connected components on the slave graph of direct
connections.
"""

from __future__ import annotations

from collections.abc import Iterable

from .system import System

__all__ = ["algebraic_loops", "describe_loop"]


def direct_edges(system: System) -> set[tuple[str, str]]:
    """``(source slave, dest slave)`` for connections from direct-feedthrough outputs."""
    edges = set()
    for c in system.connections:
        if system.variable(c.source).direct_feedthrough:
            edges.add((c.source.component, c.dest.component))
    return edges


def strongly_connected(nodes: Iterable[str], edges: set[tuple[str, str]]) -> list[list[str]]:
    """Tarjan's algorithm; components in reverse topological order, members in node order."""
    nodes = list(nodes)
    succ = {n: [d for s, d in sorted(edges) if s == n] for n in nodes}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in succ[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            out.append(sorted(comp, key=nodes.index))

    for n in nodes:
        if n not in index:
            visit(n)
    return out


def algebraic_loops(system: System) -> list[list[str]]:
    """The algebraic loops of ``system``, each as the list of its slaves."""
    edges = direct_edges(system)
    loops = []
    for comp in strongly_connected(system.slaves, edges):
        if len(comp) > 1 or (comp[0], comp[0]) in edges:
            loops.append(comp)
    return loops


def describe_loop(system: System, loop: list[str]) -> str:
    """``a.y -> b.u, b.y -> a.u``: the direct connections inside ``loop``."""
    members = set(loop)
    parts = [
        f"{c.source} -> {c.dest}"
        for c in system.connections
        if c.source.component in members
        and c.dest.component in members
        and system.variable(c.source).direct_feedthrough
    ]
    return ", ".join(parts)
