"""The bundled scenes (``*.toml``), shipped inside the package as ``claspopt.problems``.

In a checkout they live in the top-level ``problems/`` folder; pyproject.toml maps that folder
to this resource package, so a wheel install finds them too. Read them through
:func:`claspopt.scene.bundled_problems`, or solve one by name: ``claspopt solve NAME``.
"""
