"""The JSBSim plant's health check, its tangent-plane position and its energies, fast.

Each limit of the health check (ground contact below 10 m above the terrain, stall 3° past
JSBSim's stall angle of attack, |bank| > 65°, |pitch| > 45°, airspeed below 0.8 × the stall
speed √(2 m g / (ρ S C_Lmax)), NaN) is checked on both sides, on a real JSBSim state: one
trimmed flight, whose state is then set through JSBSim's own initial conditions (``ic/...`` and
``run_ic``), so no flight time is spent reaching it. Written against mutmut's survivors of
``_check``, ``_xy`` and ``_energy`` (docs/testing.md; the fast selection for
``benchmarks/mutation.py jsbsim_plant --mutants ...``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.environment.atmosphere import isa_density
from harness.environment.wind import ConstantWind
from harness.plants.contract import InitialConditions
from harness.plants.jsbsim.plant import FT, JSBSimPlant
from harness.vehicle import load_vehicle

H0 = 100.0
V0 = 21.6
X0, Y0 = 1234.0, -567.0  # x ≠ y and signs differ: a swapped or sign-flipped axis shows


@pytest.fixture(scope="module")
def plant():
    p = JSBSimPlant(1, ConstantWind(0.0))
    p.reset(InitialConditions.broadcast(1, x_east_m=X0, y_north_m=Y0, altitude_m=H0, airspeed_mps=V0, heading_rad=0.3))
    yield p
    p.close()


def _verdict(plant, check: tuple[str, float] | None = None, **ic: float) -> str:
    """The health check's reason ('' when healthy) on the trimmed state with ``ic`` overridden
    (in that order); ``check`` = (property, value) the state must then have (to 1e-6)."""
    fdm = plant.fdm()
    saved = {k: fdm[k] for k in ic}
    try:
        for k, v in ic.items():
            fdm[k] = v
        fdm.run_ic()
        if check is not None:
            assert fdm[check[0]] == pytest.approx(check[1], abs=1e-6)
        return plant._check(plant._flights[0])
    finally:
        for k, v in saved.items():
            fdm[k] = v
        fdm.run_ic()


def test_trimmed_state_is_healthy(plant):
    assert _verdict(plant) == ""
    ok, why = plant.health()
    assert ok.tolist() == [True] and why == [""]


@pytest.mark.parametrize(("deg", "sick"), [(64.4, False), (65.6, True), (-64.4, False), (-65.6, True)])
def test_bank_limit(plant, deg, sick):
    r = _verdict(plant, ("attitude/phi-rad", math.radians(deg)), **{"ic/phi-deg": deg})
    assert r == (f"loss of control (bank {deg:.0f} deg)" if sick else "")


@pytest.mark.parametrize(("deg", "sick"), [(44.4, False), (45.6, True), (-44.4, False), (-45.6, True)])
def test_pitch_limit(plant, deg, sick):
    # α held at 2° (on a level path α = θ would stall first): the path pitches with the attitude
    r = _verdict(plant, ("attitude/theta-rad", math.radians(deg)), **{"ic/alpha-deg": 2.0, "ic/theta-deg": deg})
    assert r == (f"loss of control (pitch {deg:.0f} deg)" if sick else "")


@pytest.mark.parametrize(("past_stall_deg", "sick"), [(2.5, False), (3.5, True)])
def test_stall_limit_is_three_degrees_past_jsbsims_stall_alpha(plant, past_stall_deg, sick):
    stall = math.degrees(plant.fdm()["aero/alpha-stall-rad"])
    assert 5.0 < stall < 25.0
    a = stall + past_stall_deg
    r = _verdict(plant, ("aero/alpha-rad", math.radians(a)), **{"ic/alpha-deg": a})
    assert r == (f"stall (alpha {a:.1f} deg > {stall + 3.0:.1f} deg)" if sick else "")


@pytest.mark.parametrize(("agl_m", "sick"), [(10.5, False), (9.5, True)])
def test_ground_contact_below_ten_metres(plant, agl_m, sick):
    r = _verdict(plant, **{"ic/terrain-elevation-ft": (H0 - agl_m) / FT})
    assert r == (f"ground contact (height above terrain {agl_m:.1f} m)" if sick else "")


@pytest.mark.parametrize(("fraction", "sick"), [(0.81, False), (0.79, True)])
def test_airspeed_limit_is_eight_tenths_of_the_stall_speed(plant, fraction, sick):
    veh = load_vehicle()
    v_s = math.sqrt(2.0 * veh.mass_kg * 9.80665 / (isa_density(H0) * veh.wing_area_m2 * veh.cl_max))
    assert v_s == pytest.approx(19.6, abs=0.2)
    r = _verdict(plant, ("velocities/vt-fps", fraction * v_s / FT), **{"ic/alpha-deg": 5.0, "ic/vt-fps": fraction * v_s / FT})
    if sick:
        assert r.startswith(f"airspeed {fraction * v_s:.1f} m/s below 0.8 x stall speed {v_s:.1f} m/s")
    else:
        assert r == ""


def test_nan_state_is_named(plant):
    assert _verdict(plant, **{"ic/vt-fps": math.nan}) == "NaN in the JSBSim state"


def test_position_is_the_tangent_plane_of_the_start(plant):
    """Right after reset the aircraft is where it was put (x east, y north, m); after 4 s at
    heading 0.3 rad it has moved by about V·t along (sin Ψ, cos Ψ)."""
    p = JSBSimPlant(1, ConstantWind(0.0))
    try:
        p.reset(InitialConditions.broadcast(1, x_east_m=X0, y_north_m=Y0, altitude_m=H0, airspeed_mps=V0,
                                            heading_rad=0.3))  # fmt: skip
        assert p.xy() == pytest.approx((X0, Y0), abs=1e-6)
        s = p.state()
        assert (s.x_east_m[0], s.y_north_m[0]) == pytest.approx((X0, Y0), abs=1e-6)
        assert p.thrust_energy_j()[0] == 0.0 and p.shaft_energy_j()[0] == 0.0  # nothing flown yet
        p.advance(4.0)
        x, y = p.xy()
        rec = p.record()
        assert (rec["x_east_m"][0], rec["y_north_m"][0]) == pytest.approx((x, y), abs=1e-9)
        np.testing.assert_allclose([x - X0, y - Y0], V0 * 4.0 * np.array([math.sin(0.3), math.cos(0.3)]), rtol=0.02)
        # the thrust energy is the integral of the thrust power (steady trim: P·t within 1 %)
        assert p.thrust_energy_j()[0] == pytest.approx(rec["thrust_power_w"][0] * 4.0, rel=0.01)
        # the ideal variant: no propeller loss (two integrators of the same power)
        assert p.shaft_energy_j()[0] == pytest.approx(p.thrust_energy_j()[0], rel=1e-12)
    finally:
        p.close()


def test_no_budget_unless_asked(plant):
    """The shipped aircraft integrates the budget every frame, but a plant built without
    ``energy_budget=True`` reports none."""
    assert "b_drag" in plant._flights[0].r
    assert plant.energy_budget_j() is None


def test_budget_closes_on_a_climb_in_the_rotating_earths_gravity():
    """Still air, 60 m of climb commanded and flown in 24 s: the terms sum to the thrust energy
    to 1e-4 of it (measured 1.2e-5; the still-air bound of tests/test_energy_budget.py). The
    potential energy is m g_eff Δh with g_eff = JSBSim's gravitation minus the vertical
    centrifugal part of the Earth's rotation Ω²(R + h)cos²φ (0.022 m/s² at 37° N, 2e-3 of g):
    left out, doubled, or with cos φ to the 3rd power, the identity misses by 2.4e-4 to 2.4e-3 of
    the thrust energy here."""
    p = JSBSimPlant(1, ConstantWind(0.0), energy_budget=True)
    try:
        p.reset(InitialConditions.broadcast(1, x_east_m=0.0, y_north_m=0.0, altitude_m=H0, airspeed_mps=24.0,
                                            heading_rad=0.3))  # fmt: skip
        p.command(24.0, 0.3, H0 + 60.0)
        p.advance(24.0)
        b = p.energy_budget_j()
        climb = p.state().altitude_m[0] - H0
    finally:
        p.close()
    assert b is not None and climb > 40.0
    # the climb is in the budget: m g Δh to 2e-3 (g_eff is 0.08 % below g₀ there)
    assert b["potential_energy"][0] == pytest.approx(load_vehicle().mass_kg * 9.80665 * climb, rel=2e-3)
    residual = b["thrust"][0] - sum(b[k][0] for k in b if k != "thrust")
    assert abs(residual) < 1e-4 * b["thrust"][0], (residual, b["thrust"][0], climb)
