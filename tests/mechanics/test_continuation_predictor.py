"""The second-order predictor of arclength continuation: the same path, fewer Hessian evaluations."""

import numpy as np
import pytest
from conftest import shallow_arch

from curvefold.mechanics import ContinuationOptions, Probe, continuation


def _traced(predictor: str, locate: bool):
    """The snapping arch through its limit point, and the Hessian evaluations it took per path point."""
    model, crest = shallow_arch()
    evaluate = model.evaluate
    count = {"hessians": 0}

    def counting(state, hessian=True, dr_dlam=False):
        count["hessians"] += bool(hessian or dr_dlam)
        return evaluate(state, hessian, dr_dlam)

    model.evaluate = counting
    opts = ContinuationOptions(ds=0.05, ds_max=0.3, lam_max=2.0, max_steps=25, predictor=predictor)
    probes = [Probe("w", vertex=crest[0], component="z")]
    path = continuation(model, opts, probes, on_unstable="ignore", locate_critical=locate)
    return model, path, count["hessians"] / len(path.points)


def test_second_order_prediction_finds_the_same_limit_point_with_fewer_hessians():
    _, tangent, _ = _traced("tangent", locate=True)
    model, curved, _ = _traced("second_order", locate=True)
    limits = [[c for c in p.critical_points if c.kind == "limit"] for p in (tangent, curved)]
    assert len(limits[0]) == len(limits[1]) == 1
    # the fold is located on each path independently (bisection to 1e-8 in λ): the same point
    assert limits[1][0].lam == pytest.approx(limits[0][0].lam, rel=1e-6)
    assert limits[1][0].probes["w"] == pytest.approx(limits[0][0].probes["w"], rel=1e-4)
    # the steps alone (no critical points located): fewer Hessians per point
    assert _traced("second_order", locate=False)[2] < _traced("tangent", locate=False)[2]
    # every point of the faster path is an equilibrium to the corrector's tolerance
    for p in curved.points:
        ev = model.evaluate(p.state, hessian=False)
        assert np.linalg.norm(ev.residual) <= 1e-9 * max(ev.force_scale, 1.0) + 1e-12


def test_an_unknown_predictor_is_refused():
    model, _ = shallow_arch()
    with pytest.raises(ValueError, match="predictor"):
        continuation(model, ContinuationOptions(predictor="cubic"))
