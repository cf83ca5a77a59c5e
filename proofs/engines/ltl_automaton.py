"""LTL → generalized Büchi automaton: our own tableau translation (Gerth, Peled, Vardi, Wolper,
"Simple on-the-fly automatic verification of linear temporal logic", 1995).

Why our own: the formulas are small, the atoms are our own expressions (which no library knows),
and the translation is ~100 lines whose every state can be printed. Spot would be the
well-kept library choice, but it is a C++ build with Python bindings not on PyPI.

States are *nodes* labelled with literal sets (atoms and negated atoms that must hold in the
state the node reads); a run of the automaton reads the states of a run of the mission one by
one. Acceptance: one set per ``until`` subformula ``a U b`` — the nodes that do not promise it or
already have ``b`` — each visited infinitely often. With no ``until`` every infinite run accepts.
"""

from __future__ import annotations

from dataclasses import dataclass

from spec.ltl import And, Atom, Bool, Formula, Next, Not, Or, Release, Until, nnf

__all__ = ["Automaton", "Node", "MAX_NODES", "translate"]

MAX_NODES = 20_000


@dataclass(frozen=True, slots=True)
class Node:
    """One automaton state: literals it requires now; ``initial`` if a run may start in it."""

    id: int
    positive: frozenset[Atom]
    negative: frozenset[Atom]
    initial: bool


@dataclass(frozen=True, slots=True)
class Automaton:
    """Nodes, successor ids per node, and the acceptance sets (tuples of node ids)."""

    nodes: tuple[Node, ...]
    succ: tuple[tuple[int, ...], ...]
    accepting: tuple[frozenset[int], ...]

    @property
    def initial(self) -> tuple[int, ...]:
        return tuple(n.id for n in self.nodes if n.initial)


@dataclass
class _Tab:
    incoming: set[int]
    new: list[Formula]
    old: set[Formula]
    next: set[Formula]


def translate(f: Formula) -> Automaton:
    """A generalized Büchi automaton accepting exactly the runs that satisfy ``f``.

    Raises:
        ValueError: the tableau grows beyond :data:`MAX_NODES` nodes.
    """
    g = nnf(f)
    init = -1
    done: list[tuple[set[int], frozenset[Formula], frozenset[Formula]]] = []
    index: dict[tuple[frozenset[Formula], frozenset[Formula]], int] = {}
    stack = [_Tab({init}, [g], set(), set())]
    while stack:
        node = stack.pop()
        if not node.new:
            key = (frozenset(node.old), frozenset(node.next))
            got = index.get(key)
            if got is not None:
                done[got][0].update(node.incoming)
                continue
            if len(done) >= MAX_NODES:
                raise ValueError(f"the property's automaton has more than {MAX_NODES} nodes")
            index[key] = len(done)
            done.append((set(node.incoming), key[0], key[1]))
            stack.append(_Tab({index[key]}, list(node.next), set(), set()))
            continue
        h = node.new.pop()
        if h in node.old:
            stack.append(node)
            continue
        if isinstance(h, Bool):
            if h.value:
                node.old.add(h)
                stack.append(node)
            continue
        if isinstance(h, (Atom, Not)):
            neg: Formula = h.arg if isinstance(h, Not) else Not(h)
            if neg in node.old:
                continue
            node.old.add(h)
            stack.append(node)
            continue
        node.old.add(h)
        if isinstance(h, And):
            node.new.extend([h.left, h.right])
            stack.append(node)
        elif isinstance(h, Next):
            node.next.add(h.arg)
            stack.append(node)
        elif isinstance(h, (Or, Until, Release)):
            if isinstance(h, Or):
                first, second, nxt = [h.left], [h.right], False
            elif isinstance(h, Until):  # a U b = b or (a and X(a U b))
                first, second, nxt = [h.left], [h.right], True
            else:  # a R b = b and (a or X(a R b))
                first, second, nxt = [h.right], [h.left, h.right], True
            one = _Tab(set(node.incoming), node.new + first, set(node.old),
                       node.next | ({h} if nxt else set()))
            two = _Tab(set(node.incoming), node.new + second, set(node.old), set(node.next))
            stack.extend([one, two])
        else:  # pragma: no cover - nnf leaves nothing else
            raise TypeError(f"not in normal form: {h!r}")
    return _build(g, done)


def _build(g: Formula, done: list[tuple[set[int], frozenset[Formula], frozenset[Formula]]]
           ) -> Automaton:
    nodes: list[Node] = []
    succ: list[list[int]] = [[] for _ in done]
    for i, (incoming, old, _) in enumerate(done):
        pos = frozenset(a for a in old if isinstance(a, Atom))
        neg = frozenset(a.arg for a in old if isinstance(a, Not) and isinstance(a.arg, Atom))
        nodes.append(Node(i, pos, neg, -1 in incoming))
        for j in incoming:
            if j >= 0:
                succ[j].append(i)
    untils = sorted({u for _, old, _ in done for u in old if isinstance(u, Until)}, key=repr)
    accepting = tuple(
        frozenset(i for i, (_, old, _) in enumerate(done) if u not in old or u.right in old)
        for u in untils)
    return Automaton(tuple(nodes), tuple(tuple(sorted(s)) for s in succ), accepting)
