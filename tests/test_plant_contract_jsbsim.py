"""The JSBSim plant satisfies the Plant contract (harness.plant.check_plant)."""

from harness.jsbsim_plant import JSBSimPlant
from harness.plant import check_plant
from harness.vehicle import load_vehicle
from harness.wind import ConstantWind, SinusoidalWind


def test_contract_still_air():
    v = load_vehicle()
    check_plant(lambda: JSBSimPlant(3, ConstantWind(0.0), v), airspeed_mps=21.6, altitude_m=100.0)


def test_contract_paper_wind_propeller():
    check_plant(
        lambda: JSBSimPlant(2, SinusoidalWind(), variant="propeller"), airspeed_mps=24.0, altitude_m=200.0
    )
