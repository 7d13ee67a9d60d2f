"""Tests of :mod:`tripod.control.base`: the reference tables every controller reads, and the
refusals of bad measurements, calls before ``reset`` and motions beyond the stroke."""

from __future__ import annotations

import numpy as np
import pytest

from tripod.control import (
    CompensatingController,
    Controller,
    FeedforwardController,
    PDController,
)
from tripod.exceptions import NonFiniteInputError, ParameterError, StrokeError
from tripod.parameters import Parameters
from tripod.trajectories import Line, PackagingParabola
from tripod.trajectories.reference import reference_samples

PARAMS = Parameters()


MOVE = PackagingParabola.from_params(PARAMS)


def test_off_grid_time_is_evaluated_directly():
    """A call between control instants evaluates the trajectory instead of the table."""
    pd = PDController()
    pd.reset(MOVE)
    t = 1.0003
    ref = reference_samples(PARAMS, MOVE, np.array([t]))
    np.testing.assert_allclose(pd(t, ref.l[0], ref.dl[0]).voltages, 0.0, atol=1e-12)


@pytest.mark.parametrize("make", [lambda: CompensatingController("full"), PDController,
                                  FeedforwardController])
def test_nan_measurement_is_refused(make):
    """A NaN reading raises NonFiniteInputError naming it, for every controller."""
    c = make()
    assert isinstance(c, Controller)
    c.reset(MOVE)
    with pytest.raises(NonFiniteInputError, match="l_meas"):
        c(0.0, [np.nan, 1.0, 1.0], np.zeros(3))
    with pytest.raises(NonFiniteInputError, match="dl_meas"):
        c(0.0, np.full(3, 0.95), [0.0, np.nan, 0.0])


def test_call_before_reset_and_bad_arguments_are_refused():
    """No trajectory yet, unknown variant, negative gain, 'model' servo ff on the reduced model."""
    with pytest.raises(ParameterError, match="reset"):
        PDController()(0.0, np.full(3, 0.95), np.zeros(3))
    with pytest.raises(ParameterError, match="model_variant"):
        CompensatingController("half")
    with pytest.raises(ParameterError, match="b1"):
        CompensatingController("full", b1=-1.0)
    for ff in ("model", "reference"):
        with pytest.raises(ParameterError, match="servo_feedforward"):
            CompensatingController("reduced", servo_feedforward=ff)
    with pytest.raises(ParameterError, match="trajectory"):
        PDController().reset("packaging")


def test_trajectory_beyond_the_stroke_is_refused_at_reset():
    """reset() validates the programme at every control time: StrokeError with the time."""
    with pytest.raises(StrokeError, match=r"stroke.*t = "):
        CompensatingController("full").reset(Line.vertical(start=(0.0, 0.05, 1.0), dz=0.3,
                                                          duration=1.0))
