"""What a verdict rests on: certificates (engine scripts and stand-alone problems over the independent relation), their files on disk, the solvers that re-check them, and counterexample traces.
"""
