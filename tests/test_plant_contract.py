"""Every plant satisfies the same contract (harness.plant.check_plant)."""

import pytest

from harness.plant import check_plant
from harness.pointmass import PointMassPlant
from harness.wind import ConstantWind, SinusoidalWind


@pytest.mark.parametrize("wind", [ConstantWind(0.0), SinusoidalWind()], ids=["still", "paper-wind"])
def test_pointmass_satisfies_contract(vehicle, rho, v_star, wind):
    check_plant(lambda: PointMassPlant(6, wind, vehicle, rho, 0.2), airspeed_mps=v_star)
