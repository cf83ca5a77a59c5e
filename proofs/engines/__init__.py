"""The decision procedures: the z3 engine and the explicit-state engine, bounded model checking, Spacer, the compositional and per-SCC budget reasoning, safety and termination, unsat cores, and the temporal properties' automata and products.
"""
