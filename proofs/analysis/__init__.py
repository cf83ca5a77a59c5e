"""Probabilistic analysis (``aprim analyze``): the mission as an absorbing Markov chain, and the rates it is solved with.
"""
