"""Shared fixtures: scene factories."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"


def clasp(theta_A: float, theta_B: float, method: str = "shooting", **kw) -> dict:
    """A scene dict for the ideal clasp."""
    options = kw.pop("options", {})
    return {"model": "ideal_clasp", "method": method, "effects": kw.pop("effects", []),
            "params": {"theta_A_deg": theta_A, "theta_B_deg": theta_B, **kw},
            "options": options}


@pytest.fixture
def problems() -> Path:
    return PROBLEMS
