"""Scenes: plain-data problem descriptions, loaded from TOML and validated before anything is built.

A scene names a ``model``, the ``method`` that solves it, the ``effects`` (physical terms) it
switches on, its ``params`` and, optionally, per-method ``options``::

    model = "ideal_clasp"
    method = "shooting"
    effects = []
    [params]
    theta_A_deg = 46.5
    theta_B_deg = 27.0
    [options.shooting]
    rtol = 1e-13

Every key is checked against the model's specification (see :mod:`claspopt.models`); any
problem raises :class:`SceneError` naming the key, the bad value, what is allowed and, for a
misspelt key, the closest valid one. There are no silent defaults: :meth:`Scene.describe`
lists every value and whether it was defaulted.
"""

from __future__ import annotations

import difflib
import importlib.resources
import stat
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from .models import get_model
from .spec import REQUIRED, TIERS, ModelSpec, Param, SceneError, close_match, scene_tier, show

__all__ = ["Param", "ModelSpec", "Scene", "SceneError", "load_scene", "parse_value",
           "bundled_problems", "bundled_scenes", "scene_tier", "TIERS"]

TOP_LEVEL_KEYS = ("model", "method", "effects", "params", "options", "description", "tier")


@dataclass(frozen=True)
class Scene:
    """A validated scene. ``params`` holds every parameter (given or defaulted)."""

    model: str
    method: str
    effects: tuple[str, ...]
    params: Mapping[str, Any]
    options: Mapping[str, Mapping[str, Any]]
    defaulted: frozenset[str] = frozenset()
    description: str = ""
    source: str | None = None

    @property
    def spec(self) -> ModelSpec:
        return get_model(self.model)

    def method_options(self, method: str | None = None) -> dict[str, Any]:
        """All options of ``method`` (default: the scene's), defaults filled in."""
        method = method or self.method
        given = dict(self.options.get(method, {}))
        for p in self.spec.options.get(method, ()):
            given.setdefault(p.name, p.default)
        return given

    def with_params(self, **overrides: Any) -> Scene:
        """A new validated scene with some params replaced."""
        return _validated(
            self.spec,
            method=self.method,
            effects=self.effects,
            params={**{k: v for k, v in self.params.items() if k not in self.defaulted},
                    **overrides},
            options=self.options,
            description=self.description,
            source=self.source,
        )

    def with_method(self, method: str) -> Scene:
        """A new validated scene solved by another method."""
        return replace(self, method=_check_method(self.spec, method))

    def to_dict(self, defaults: bool = True) -> dict[str, Any]:
        """The scene as plain data; ``defaults=False`` leaves out the defaulted params (what a
        scene file would say), so that the data reloads to the same scene."""
        params = {k: v for k, v in self.params.items() if defaults or k not in self.defaulted}
        return {
            "model": self.model,
            "method": self.method,
            "effects": list(self.effects),
            "params": params,
            "options": {k: dict(v) for k, v in self.options.items()},
        }

    def describe(self) -> str:
        """Every active term and parameter, and whether it was defaulted."""
        spec = self.spec
        lines = [
            f"scene:   {self.source or '<dict>'}",
            f"model:   {self.model}  ({spec.doc})",
            f"method:  {self.method}  (accepted: {', '.join(spec.methods)})",
            f"effects: {', '.join(self.effects) if self.effects else '(none)'}"
            f"  (available: {', '.join(spec.effects) if spec.effects else 'none'})",
            "params:",
        ]
        width = max(len(p.name) for p in spec.params)
        for p in spec.params:
            tag = "default" if p.name in self.defaulted else "given"
            lines.append(f"  {p.name:<{width}} = {self.params[p.name]!r:<14} [{tag}]  {p.doc}")
        opts = spec.options.get(self.method, ())
        if opts:
            lines.append(f"options ({self.method}):")
            given = self.options.get(self.method, {})
            w = max(len(p.name) for p in opts)
            for p in opts:
                tag = "given" if p.name in given else "default"
                val = given.get(p.name, p.default)
                lines.append(f"  {p.name:<{w}} = {val!r:<14} [{tag}]  {p.doc}")
        return "\n".join(lines)


def _check_method(spec: ModelSpec, method: Any) -> str:
    if not isinstance(method, str) or method not in spec.methods:
        raise SceneError(
            f"method: got {method!r}, expected one of {', '.join(spec.methods)} for model "
            f"{spec.name!r}"
            + (close_match(method, spec.methods) if isinstance(method, str) else "")
        )
    return method


def _validated(
    spec: ModelSpec,
    *,
    method: Any,
    effects: Any,
    params: Mapping[str, Any],
    options: Mapping[str, Any],
    description: str = "",
    source: str | None = None,
) -> Scene:
    method = _check_method(spec, method)
    if not isinstance(effects, list | tuple) or not all(isinstance(e, str) for e in effects):
        raise SceneError(f"effects: got {effects!r}, expected a list of strings")
    for e in effects:
        if e not in spec.effects:
            allowed = ", ".join(spec.effects) if spec.effects else "none"
            raise SceneError(
                f"effects: unknown effect {e!r} for model {spec.name!r}; allowed: {allowed}"
                + close_match(e, spec.effects)
            )
    if len(set(effects)) != len(effects):
        raise SceneError(f"effects: {list(effects)!r} lists an effect twice")
    for e in spec.required_effects:
        if e not in effects:
            raise SceneError(
                f"effects: model {spec.name!r} requires the effect {e!r}; got {list(effects)!r}"
            )
    if not isinstance(params, Mapping):
        raise SceneError(f"params: expected a table, got {params!r}")
    filled: dict[str, Any] = {}
    for key, value in params.items():
        filled[key] = spec.param(key).validate(value, "params")
    defaulted = set()
    for p in spec.params:
        if p.name not in filled:
            if p.default is REQUIRED:
                raise SceneError(
                    f"params: missing required key {p.name!r} for model {spec.name!r}; "
                    f"expected {p.allowed()}"
                )
            filled[p.name] = p.default
            defaulted.add(p.name)
    if not isinstance(options, Mapping):
        raise SceneError(f"options: expected a table of per-method tables, got {options!r}")
    checked_opts: dict[str, dict[str, Any]] = {}
    for m, table in options.items():
        _check_method(spec, m)
        if not isinstance(table, Mapping):
            raise SceneError(f"options.{m}: expected a table, got {table!r}")
        known = {p.name: p for p in spec.options.get(m, ())}
        checked_opts[m] = {}
        for key, value in table.items():
            if key not in known:
                raise SceneError(
                    f"options.{m}: unknown key {key!r}; allowed: "
                    + (", ".join(known) if known else "none")
                    + close_match(key, known)
                )
            checked_opts[m][key] = known[key].validate(value, f"options.{m}")
    scene = Scene(
        model=spec.name,
        method=method,
        effects=tuple(effects),
        params=filled,
        options=checked_opts,
        defaulted=frozenset(defaulted),
        description=description,
        source=source,
    )
    if spec.check is not None:
        spec.check(scene)
    return scene


def bundled_problems() -> Path:
    """The directory of the bundled scenes: the resource package ``claspopt.problems``.

    In a checkout (editable install) it is the top-level ``problems/`` folder, in a wheel
    install ``site-packages/claspopt/problems``; pyproject.toml maps the one to the other.

    Raises
    ------
    SceneError
        If the package is installed so that its data are not plain files (a zip import).
    """
    folder = importlib.resources.files("claspopt.problems")
    if not isinstance(folder, Path):
        raise SceneError(f"the bundled scenes are in {str(folder)!r}, not a directory; "
                         "install claspopt unzipped (pip install claspopt)")
    return folder


def bundled_scenes() -> dict[str, Path]:
    """The bundled scenes by name (the file stem, e.g. ``clasp_friction_example``), sorted."""
    return {p.stem: p for p in sorted(bundled_problems().glob("*.toml"))}


def _scene_path(source: str | Path) -> Path:
    """The file of ``source``: the path if it exists, else the bundled scene of that name
    (``NAME`` or ``NAME.toml``, no folder part); :class:`SceneError` with close matches for a
    bare name that is neither."""
    path = Path(source)
    try:
        exists = path.exists()
    except (OSError, ValueError):  # a name too long or holding a NUL: read_scene_file says so
        return path
    if exists or len(path.parts) != 1 or path.suffix not in ("", ".toml"):
        return path  # an existing path wins; a path with a folder part is never a name
    scenes = bundled_scenes()
    name = path.stem if path.suffix == ".toml" else path.name
    if name in scenes:
        return scenes[name]
    near = difflib.get_close_matches(name, list(scenes), n=3, cutoff=0.5)
    hint = f"; close matches: {', '.join(near)}" if near else ""
    raise SceneError(f"scene {str(source)!r}: no such file and no bundled scene of that name"
                     f"{hint} (claspopt list shows the {len(scenes)} bundled scenes)")


#: the largest scene file read (a scene is a few hundred bytes; this refuses /dev/zero & co.)
MAX_SCENE_BYTES = 1 << 20


def read_scene_file(path: Path) -> dict[str, Any]:
    """The TOML table of a scene file; :class:`SceneError` naming the path and the reason for
    anything that is not a readable, UTF-8, valid TOML regular file of reasonable size."""
    where = f"scene file {str(path)!r}"
    try:
        st = path.stat()
    except FileNotFoundError:
        raise SceneError(f"{where} does not exist") from None
    except OSError as exc:
        raise SceneError(f"{where} cannot be read: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise SceneError(f"{where} is a directory, expected a TOML file")
    if not stat.S_ISREG(st.st_mode):
        raise SceneError(f"{where} is not a regular file (a device, FIFO or socket), "
                         "expected a TOML file")
    if st.st_size > MAX_SCENE_BYTES:
        raise SceneError(f"{where} has {st.st_size} bytes; a scene has at most "
                         f"{MAX_SCENE_BYTES}")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SceneError(f"{where} cannot be read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(f"{where} is not UTF-8 text (byte {exc.start}: "
                         f"{raw[exc.start:exc.start + 1]!r}); save it as UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{where} is not valid TOML: {exc}") from None
    except RecursionError:
        raise SceneError(f"{where} is not valid TOML: nested too deeply") from None


def parse_value(text: str) -> Any:
    """Parse a ``--set`` value as one TOML value (``1``, ``2.5``, ``true``, ``"x"``), else text.

    A value that spans lines or holds control characters is refused: one ``--set`` sets one
    key, and a newline would let a second assignment slip in unseen.
    """
    if any(ord(c) < 32 or ord(c) == 127 for c in text):
        raise SceneError(f"--set: value {show(text)} holds a newline or control character; "
                         "give one KEY=VALUE per --set")
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text
    except RecursionError:
        raise SceneError(f"--set: value {show(text)} is nested too deeply") from None


def apply_overrides(data: dict[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """Apply ``KEY=VALUE`` overrides: ``KEY`` is a param, or ``METHOD.OPTION`` for an option."""
    data = {**data, "params": dict(data.get("params", {})),
            "options": {k: dict(v) for k, v in data.get("options", {}).items()}}
    if isinstance(overrides, str):
        raise SceneError(f"--set: got the string {show(overrides)}, expected a list of "
                         "KEY=VALUE strings")
    for item in overrides:
        if not isinstance(item, str) or "=" not in item:
            raise SceneError(f"--set: got {show(item)}, expected KEY=VALUE")
        key, text = item.split("=", 1)
        key = key.strip()
        if not key or any(ord(c) < 33 or ord(c) == 127 for c in key):
            raise SceneError(f"--set: key {show(key)} in {show(item)} is empty or holds "
                             "white space or control characters; expected KEY=VALUE")
        value = parse_value(text.strip())
        if "." in key:
            method, opt = key.split(".", 1)
            data["options"].setdefault(method, {})[opt] = value
        else:
            data["params"][key] = value
    return data


def load_scene(
    source: str | Path | Mapping[str, Any],
    overrides: Iterable[str] = (),
    method: str | None = None,
    **params: Any,
) -> Scene:
    """Load and validate a scene from a TOML file or a mapping.

    Parameters
    ----------
    source:
        Path to a TOML file, the name of a bundled scene (``clasp_friction_example``; an
        existing path of that name wins), or a mapping with the same structure.
    overrides:
        ``KEY=VALUE`` strings (the CLI's ``--set``).
    method:
        Replace the scene's method.
    **params:
        Parameter overrides as Python values.

    Raises
    ------
    SceneError
        On any unknown key, unknown model/method/effect, wrong type or out-of-range value.
    """
    origin: str | None = None
    if isinstance(source, Mapping):
        data = dict(source)
    elif isinstance(source, str | Path):
        path = _scene_path(source)
        origin = str(source) if path == Path(source) else str(path)
        data = read_scene_file(path)
    else:
        raise SceneError(f"scene: got {show(source)} ({type(source).__name__}), expected a "
                         "path to a TOML file, a mapping or a Scene")
    for key in data:
        if key not in TOP_LEVEL_KEYS:
            raise SceneError(
                f"unknown top-level key {key!r}; allowed: {', '.join(TOP_LEVEL_KEYS)}"
                + close_match(key, TOP_LEVEL_KEYS)
            )
    if "model" not in data:
        raise SceneError("missing top-level key 'model'")
    spec = get_model(data["model"])
    for key, kind in (("params", "a table of parameters"),
                      ("options", "a table of per-method tables")):
        if key in data and not isinstance(data[key], Mapping):
            raise SceneError(f"{key}: got {show(data[key])}, expected {kind}")
    for m, table in data.get("options", {}).items():
        if not isinstance(table, Mapping):
            raise SceneError(f"options.{m}: got {show(table)}, expected a table of options")
    data = apply_overrides(data, overrides)
    data["params"].update(params)
    if method is not None:
        data["method"] = method
    description = data.get("description", "")
    if not isinstance(description, str):
        raise SceneError(f"description: got {description!r}, expected a string")
    scene_tier(data)
    return _validated(
        spec,
        method=data.get("method", spec.default_method),
        effects=data.get("effects", []),
        params=data["params"],
        options=data["options"],
        description=description,
        source=origin,
    )
