"""Cost growth (issue 12, item 5): the fit, the measuring loop and the section's registration.
No wall-clock assertions: the fit is checked on synthetic times of known exponent."""

from __future__ import annotations

import numpy as np
import pytest

from claspopt.bench_growth import BENCHES, NOT_RUN, cases
from claspopt.numerics.growth import GrowthCase, fit_exponent, measure_growth
from claspopt.reporting.bench import collect_benches


@pytest.mark.parametrize("p", [-0.5, 0.0, 1.0, 1.5, 3.0])
def test_fit_recovers_a_power_law(p):
    n = np.array([8, 16, 32, 64])
    assert fit_exponent(n, 2e-3 * n**p) == pytest.approx(p, abs=1e-12)


def test_fit_is_the_least_squares_slope_of_noisy_logs():
    n = np.array([10.0, 20.0, 40.0])
    t = n**2 * np.exp([0.1, -0.2, 0.1])
    slope = np.sum((np.log(n) - np.log(n).mean()) * np.log(t)) / np.sum(
        (np.log(n) - np.log(n).mean())**2)
    assert fit_exponent(n, t) == pytest.approx(slope, rel=1e-12)


@pytest.mark.parametrize("sizes, times", [([8], [1.0]), ([8, 8], [1.0, 2.0]),
                                          ([8, 16], [1.0, 0.0]), ([0, 16], [1.0, 2.0])])
def test_fit_rejects_what_has_no_slope(sizes, times):
    with pytest.raises(ValueError, match="fit_exponent"):
        fit_exponent(sizes, times)


def test_measure_growth_times_every_size_and_takes_measured_runs():
    calls = []

    def make(n):
        return lambda: calls.append(n)

    rows = measure_growth([
        GrowthCase("m", "timed", "n", (2, 4), make, repeat=2),
        GrowthCase("m", "one run", "nodes", measured=lambda: ([10, 20, 40], [1.0, 4.0, 16.0])),
    ])
    assert calls == [2, 2, 4, 4, 2, 4]  # round-robin: warm-up + sample, then a sample
    assert rows[0]["sizes"] == [2.0, 4.0] and len(rows[0]["times_s"]) == 2
    assert rows[1]["exponent"] == pytest.approx(2.0, abs=1e-12)
    assert rows[1]["times_text"] == "1e+03, 4e+03, 1.6e+04"
    with pytest.raises(ValueError, match="make or measured"):
        measure_growth([GrowthCase("m", "nothing", "n", (1, 2))])


def test_cost_growth_covers_every_method_and_is_registered():
    assert collect_benches()["cost_growth"][1] is BENCHES["cost_growth"]
    listed = {(c.model, c.method.split(":")[0]) for c in cases(True)}
    listed |= {(m, meth) for m, meth, _ in NOT_RUN}
    assert {("ideal_clasp", "shooting"), ("ideal_clasp", "nlp"), ("capstan", "shooting"),
            ("capstan", "ocp"), ("rod_on_cylinder", "collocation"),
            ("rod_on_cylinder", "complementarity"), ("elastic_capstan", "max_tension"),
            ("elastic_clasp", "nlp")} <= listed
    for c in cases(True):
        assert (c.measured is not None) or (len(c.sizes) >= 2 and list(c.sizes) ==
                                             sorted(c.sizes))
