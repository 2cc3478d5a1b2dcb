"""Reports: ``reproduce`` (the main job), the claims report, the bench harness and the figures.

Nothing below this package imports it: the model packages hold their claim checks and bench
cases as data plus small functions, named by their :class:`~claspopt.spec.ModelSpec`, and the
modules here run them and write the tables and figures.
"""
