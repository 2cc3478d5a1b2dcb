"""Full opening-angle curves of the Fig. 2 rods (slow: run with ``pytest -m slow``)."""

import pytest

from claspopt.rod.curves import FIG2_RODS, arc_transitions, opening_angle_curve


@pytest.mark.slow
@pytest.mark.parametrize("case", FIG2_RODS, ids=lambda c: c.name)
def test_contact_type_consistent_along_curve(case):
    rows, _ = opening_angle_curve(case)
    trans = arc_transitions(case, rows)
    limit = max(trans.values(), default=0.0)
    for r in rows:
        # where the arc is admissible complementarity finds an arc, and vice versa
        assert (r["arc_status"] == "success") == (r["contact"] == "arc"), r
        if r["contact"] == "arc":
            assert r["f_z"] > limit
            assert abs(r["phi_comp_deg"] - r["phi_arc_deg"]) < 0.05
    # phi is monotone in the load along the whole curve (the paper: angles decrease with f_z)
    phis = [r["phi_deg"] for r in rows]  # loads decrease along rows
    assert all(b >= a - 1e-9 for a, b in zip(phis[:-1], phis[1:], strict=True))
