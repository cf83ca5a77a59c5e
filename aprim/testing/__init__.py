"""Test helpers for aprim missions: :mod:`aprim.testing.strategies` (Hypothesis strategies).

Importing this package imports nothing; the strategies need the ``test`` extra (Hypothesis).
"""

__all__: list[str] = []
