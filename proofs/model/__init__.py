"""The mission as the checkers see it: the z3 encoding, the row graph and its facts, the counter-free value graph, the Horn encoding, and the SMT-LIB2 text of contracts and of the independent transition relation.
"""
