"""Registry of models: each model package contributes a :class:`~claspopt.scene.ModelSpec`.

Specs are plain data and import nothing heavy; solvers are imported only when a scene is solved.
"""

from __future__ import annotations

from .scene import ModelSpec, SceneError, _close

__all__ = ["MODELS", "get_model", "register"]

MODELS: dict[str, ModelSpec] = {}


def register(spec: ModelSpec) -> ModelSpec:
    """Add a model specification to the registry (used by the model packages)."""
    MODELS[spec.name] = spec
    return spec


def get_model(name: object) -> ModelSpec:
    """The specification of model ``name``; :class:`SceneError` if there is none."""
    _load_builtin()
    if not isinstance(name, str) or name not in MODELS:
        hint = _close(name, MODELS) if isinstance(name, str) else ""
        raise SceneError(
            f"model: got {name!r}, expected one of {', '.join(sorted(MODELS))}" + hint
        )
    return MODELS[name]


def _load_builtin() -> None:
    if MODELS:
        return
    from .capstan import spec as _capstan  # noqa: F401
    from .clasp import spec as _clasp  # noqa: F401
    from .rod import spec as _rod  # noqa: F401
