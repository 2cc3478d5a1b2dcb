"""The one registry of models: each model package contributes a :class:`~claspopt.spec.ModelSpec`
that names its parameters, effects, methods, claim checks and benchmark cases.

Specs are plain data and import nothing heavy (methods, claims and benches are module strings
imported on use), so validating a scene never imports CasADi. To add a model, write its
``spec.py`` and list its spec in :data:`MODELS` below.
"""

from __future__ import annotations

from .capstan.spec import CAPSTAN
from .clasp.spec import IDEAL_CLASP
from .elastic.spec import ELASTIC_CLASP
from .elastic_capstan.spec import ELASTIC_CAPSTAN
from .rod.spec import ROD_ON_CYLINDER
from .sliding_clasp.spec import SLIDING_CLASP
from .spec import ModelSpec, SceneError, close_match

__all__ = ["MODELS", "get_model"]

#: every model, in the order of the reports
MODELS: dict[str, ModelSpec] = {s.name: s for s in (IDEAL_CLASP, CAPSTAN, ROD_ON_CYLINDER,
                                                   ELASTIC_CLASP, ELASTIC_CAPSTAN,
                                                   SLIDING_CLASP)}


def get_model(name: object) -> ModelSpec:
    """The specification of model ``name``; :class:`SceneError` if there is none."""
    if not isinstance(name, str) or name not in MODELS:
        hint = close_match(name, MODELS) if isinstance(name, str) else ""
        raise SceneError(
            f"model: got {name!r}, expected one of {', '.join(sorted(MODELS))}" + hint
        )
    return MODELS[name]
