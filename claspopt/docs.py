"""``python -m claspopt.docs [OUTDIR]``: the API reference, generated from the NumPy-style
docstrings by pdoc (the ``docs`` extra: ``pip install 'claspopt[docs]'``).

Writes static HTML into OUTDIR (default ``docs/api``; open ``index.html``). Every warning pdoc
raises (a module that fails to import, a docstring it cannot parse, a broken cross-reference)
is printed and makes the exit status 1, so a docs build is clean or it fails.
"""

from __future__ import annotations

import pkgutil
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

__all__ = ["api_modules", "build_docs", "main"]


def api_modules() -> list[str]:
    """Every module of the package but ``__main__``. pdoc follows a package's ``__all__``,
    which lists names, not submodules, so it would leave out the submodules of a package with
    ``__all__``; they are named here."""
    import claspopt

    found = pkgutil.walk_packages(claspopt.__path__, prefix="claspopt.")
    return ["claspopt", *sorted(m.name for m in found if not m.name.endswith("__main__"))]


#: pdoc's note that a named module was reached already through its package: an artefact of
#: naming every module (see :func:`api_modules`), not a problem of the documentation
_ALREADY_ADDED = "but a module with this name has already been added"


def build_docs(out: Path) -> list[str]:
    """Render the API reference of :mod:`claspopt` into ``out``.

    Parameters
    ----------
    out
        Output directory (created if needed).

    Returns
    -------
    list of str
        The warnings pdoc raised while rendering (empty for a clean build).

    Raises
    ------
    ModuleNotFoundError
        If pdoc is not installed (the ``docs`` extra).
    """
    import pdoc
    import pdoc.render

    pdoc.render.configure(docformat="numpy", search=False)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pdoc.pdoc(*api_modules(), output_directory=Path(out))
    return [f"{w.category.__name__}: {w.message}" for w in caught
            if _ALREADY_ADDED not in str(w.message)]


def main(argv: Sequence[str] | None = None) -> int:
    """Build the docs; exit status 0 (clean), 1 (warnings) or 2 (pdoc not installed)."""
    args = list(sys.argv[1:] if argv is None else argv)
    out = Path(args[0] if args else "docs/api")
    try:
        problems = build_docs(out)
    except ModuleNotFoundError as exc:
        if exc.name != "pdoc":
            raise
        print("claspopt: error: the API docs need pdoc; install the extra: "
              "pip install 'claspopt[docs]'", file=sys.stderr)
        return 2
    for text in problems:
        print(f"claspopt docs: {text}", file=sys.stderr)
    print(f"API reference written to {out}/index.html"
          + (f" with {len(problems)} warnings" if problems else ""))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
