"""The point-mass plant's control laws as physics: feedback-linearized tracking, the saturation
priority of the module docstring, the 6-DOF traits (autopilot heading loop, stall-protected bank
schedule, propeller efficiency), and what the plant records and reports.

The numpy reference is evaluated directly (``_controls_and_rates`` at chosen states, as
tests/test_pointmass.py's Newton check does); flights are a few seconds. Written against
mutmut's survivors of ``harness/plants/pointmass/model.py`` (docs/testing.md).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from harness.environment.wind import ConstantWind, SinusoidalWind
from harness.plants.contract import HISTORY_COLUMNS, InitialConditions
from harness.plants.pointmass.model import PointMassPlant

WIND = SinusoidalWind(
    mean_speed_mps=9.5, direction_deg=70.0, amplitude_x=0.3, amplitude_y=0.2, wavenumber_rad_per_m=4e-3
)


def _plant(vehicle, rho, wind=None, n=1, **kw):
    kw.setdefault("backend", "numpy")
    return PointMassPlant(n, wind or ConstantWind(0.0), vehicle, rho, 0.2, **kw)


def _ic(n, v, heading=0.0, x=0.0, y=0.0, altitude=0.0):
    return InitialConditions.broadcast(n, x_east_m=x, y_north_m=y, altitude_m=altitude, airspeed_mps=v,
                                       heading_rad=heading)  # fmt: skip


def _at(plant, v_mps, psi, gam, vc_mps, psic, x=0.0, y=0.0, h=0.0):
    """Normalized state (7, n) at SI values, with the commands set; returns (dy, p, cl, mu)."""
    n = plant.n_flights
    plant.reset(_ic(n, v_mps, psi, x, y, h))
    plant._y[2] = gam
    plant.command(vc_mps, psic, 0.0)
    dy, p, cl, mu, _ = plant._controls_and_rates(plant._y, 0.0)
    return dy, p, cl, mu


@pytest.mark.parametrize(
    "wind", [ConstantWind(0.0), ConstantWind(8.0, 211.0), WIND], ids=["still", "constant", "sinusoidal"]
)
def test_unsaturated_tracking_is_first_order_in_every_wind(vehicle, rho, wind, rng):
    """Feedback linearization: where no limit binds, V̄' = −K_V(V̄ − V̄_c), Ψ' = −K_Ψ·wrap(Ψ − Ψ_c)
    and γ' = −K_γ γ exactly (normalized time), whatever the wind and its gradient."""
    n = 40
    gains = (0.4, 0.7, 0.9)
    plant = _plant(vehicle, rho, wind, n, tracking_gains_per_s=gains)
    v = rng.uniform(26.0, 32.0, n)
    psi = rng.uniform(-math.pi, math.pi, n)
    psi[:10] = math.pi - 0.01  # half of these are commanded across ±π: the short way is 0.03 rad
    dpsi = rng.uniform(-0.05, 0.05, n)
    psic = psi + dpsi
    psic[:5] = -math.pi + 0.02
    dpsi[:5] = 0.03
    gam = rng.uniform(-0.02, 0.02, n)
    dv = rng.uniform(-0.5, 0.5, n)
    dy, p, cl, mu = _at(
        plant, v, psi, gam, v + dv, psic, rng.uniform(-500, 500, n), rng.uniform(-500, 500, n)
    )
    # nothing saturated (so the laws must hold exactly)
    assert np.all(np.abs(mu) < vehicle.bank_max_rad - 0.05) and np.all(cl < vehicle.cl_max - 0.1)
    assert np.all(p > plant._pmin) and np.all(p < plant._pmax)
    tn, vn = plant.norm.time_s, plant.norm.v_n_mps
    np.testing.assert_allclose(dy[0], gains[0] * tn * dv / vn, rtol=1e-9, atol=1e-13)
    np.testing.assert_allclose(dy[1], gains[1] * tn * dpsi, rtol=1e-9, atol=1e-13)
    np.testing.assert_allclose(dy[2], -gains[2] * tn * gam, rtol=1e-9, atol=1e-13)
    # and the position rates are the air-relative velocity plus the wind at the aircraft
    w = wind.velocity(plant._y[3] * plant.norm.length_m, plant._y[4] * plant.norm.length_m, 0.0, 0.0)
    np.testing.assert_allclose(dy[3] * vn, v * np.cos(gam) * np.sin(psi) + w[..., 0], rtol=1e-12)
    np.testing.assert_allclose(dy[4] * vn, v * np.cos(gam) * np.cos(psi) + w[..., 1], rtol=1e-12)
    np.testing.assert_allclose(dy[5] * vn, v * np.sin(gam), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(dy[6], p)  # the energy row integrates the thrust power


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["right", "left"])
def test_bank_limit_keeps_altitude(vehicle, rho, sign):
    """(1) A hard turn at 30 m/s banks exactly μ_max and keeps the vertical lift: γ' = 0, C_L =
    1/(ρ̄ V̄² cos μ_max)."""
    plant = _plant(vehicle, rho)
    dy, p, cl, mu = _at(plant, 30.0, 0.0, 0.0, 30.0, sign * 1.5)
    assert mu[0] == pytest.approx(sign * vehicle.bank_max_rad, rel=1e-12)
    assert dy[2, 0] == pytest.approx(0.0, abs=1e-14)
    q = plant.norm.rho_bar * (30.0 / plant.norm.v_n_mps) ** 2
    assert cl[0] == pytest.approx(1.0 / (q * math.cos(vehicle.bank_max_rad)), rel=1e-12)
    assert dy[1, 0] * sign > 0  # turns toward the command


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["right", "left"])
def test_clmax_turn_gives_way_before_altitude(vehicle, rho, sign):
    """(2) Just above stall speed C_L = C_Lmax: the bank shrinks to cos μ = 1/(ρ̄V̄²C_Lmax) and
    the altitude is kept (γ' = 0)."""
    plant = _plant(vehicle, rho)
    dy, p, cl, mu = _at(plant, 21.0, 0.0, 0.0, 21.0, sign * 1.5)
    q = plant.norm.rho_bar * (21.0 / plant.norm.v_n_mps) ** 2
    assert cl[0] == pytest.approx(vehicle.cl_max, rel=1e-12)
    assert mu[0] == pytest.approx(sign * math.acos(1.0 / (q * vehicle.cl_max)), rel=1e-12)
    assert abs(mu[0]) < vehicle.bank_max_rad
    assert dy[2, 0] == pytest.approx(0.0, abs=1e-14)


def test_below_stall_the_vertical_lift_gives_way_wings_level(vehicle, rho):
    """(2) At 17 m/s (stall 19.7 m/s) even wings-level lift needs more than C_Lmax: C_L = C_Lmax,
    μ = 0 and the aircraft sinks at γ' = (ρ̄V̄²C_Lmax − 1)/V̄."""
    plant = _plant(vehicle, rho)
    dy, p, cl, mu = _at(plant, 17.0, 0.0, 0.0, 17.0, 1.0)
    vb = 17.0 / plant.norm.v_n_mps
    q = plant.norm.rho_bar * vb**2
    assert cl[0] == pytest.approx(vehicle.cl_max, rel=1e-12) and mu[0] == 0.0
    assert dy[2, 0] == pytest.approx((q * vehicle.cl_max - 1.0) / vb, rel=1e-12)
    assert dy[2, 0] < 0
    assert dy[1, 0] == 0.0  # no lift left to turn with


def test_lift_never_points_down(vehicle, rho):
    """(3) Pulled hard nose-down (γ = 0.5 rad above a γ_c = 0 with K_γ = 5/s): N_v ≥ 0, so the
    lift is zero (C_Lmin = 0), not negative, and the aircraft falls at γ' = −cos γ / V̄."""
    plant = _plant(vehicle, rho, tracking_gains_per_s=(0.5, 0.5, 5.0))
    dy, p, cl, mu = _at(plant, 30.0, 0.0, 0.5, 30.0, 0.0)
    assert cl[0] == 0.0
    assert dy[2, 0] == pytest.approx(-math.cos(0.5) / (30.0 / plant.norm.v_n_mps), rel=1e-12)


def test_clmin_keeps_the_bank_angle(vehicle, rho):
    """(3) With C_Lmin = 0.7 (hypothetical; the paper's vehicle has 0) a fast gentle turn flies
    C_L = C_Lmin at the bank the laws asked for, and climbs (more lift than weight)."""
    veh = dataclasses.replace(vehicle, cl_min=0.7)
    dy0, _, cl0, mu0 = _at(_plant(vehicle, rho), 35.0, 0.0, 0.0, 35.0, 0.1)
    dy, _, cl, mu = _at(_plant(veh, rho), 35.0, 0.0, 0.0, 35.0, 0.1)
    assert cl0[0] < 0.7 and cl[0] == pytest.approx(0.7, rel=1e-12)
    assert mu[0] == pytest.approx(mu0[0], rel=1e-12) and mu[0] > 0
    assert dy[2, 0] > 0 and dy[1, 0] > dy0[1, 0]
    # where the laws ask for more than C_Lmin (slow turns, C_L 0.9-1.3) the limit does not bind:
    # the same controls and rates as without it
    v = np.array([22.0, 24.0, 26.0])
    dy0, p0, cl0, mu0 = _at(_plant(vehicle, rho, n=3), v, 0.0, 0.0, v, 0.3)
    dy, p, cl, mu = _at(_plant(veh, rho, n=3), v, 0.0, 0.0, v, 0.3)
    assert np.all(cl0 > 0.8)
    np.testing.assert_array_equal(cl, cl0)
    np.testing.assert_array_equal(mu, mu0)
    np.testing.assert_array_equal(dy, dy0)


@pytest.mark.parametrize("p_min_w", [None, 90.0], ids=["paper-pmin-0", "pmin-90W"])
def test_power_limits_give_way_last(vehicle, rho, p_min_w):
    """(4) Commanded 45 m/s at 30 m/s: P = P_max; commanded 15 m/s: P = P_min; the airspeed rate
    is then (P̄/V̄ − D̄) instead of the first-order law, the turn and altitude laws still hold.
    The paper's vehicle has P_min = 0; a hypothetical idle power of 90 W is held too."""
    if p_min_w is not None:
        vehicle = dataclasses.replace(vehicle, p_min_w=p_min_w)
    plant = _plant(vehicle, rho, n=2)
    dy, p, cl, mu = _at(plant, 30.0, 0.0, 0.0, np.array([45.0, 15.0]), 0.05)
    pw = p * plant.norm.power_w
    assert pw == pytest.approx([vehicle.p_max_w, vehicle.p_min_w], rel=1e-12)
    vb = 30.0 / plant.norm.v_n_mps
    drag = plant.norm.rho_bar * vb**2 * (vehicle.cd0 + vehicle.k_induced * cl**2)
    np.testing.assert_allclose(dy[0], p / vb - drag, rtol=1e-12)
    np.testing.assert_allclose(dy[1], 0.5 * plant.norm.time_s * 0.05, rtol=1e-9)
    np.testing.assert_allclose(dy[2], 0.0, atol=1e-14)


def test_autopilot_heading_loop_banks_in_proportion_to_the_error(vehicle, rho):
    """heading_bank_gain k: μ = k·(Ψ_c − Ψ) (small errors, wrapped), clipped at μ_max; the
    vertical lift still holds the altitude."""
    k = 1.5
    plant = _plant(vehicle, rho, n=4, heading_bank_gain=k)
    psi = np.array([0.0, 0.0, math.pi - 0.05, 0.0])
    psic = np.array([0.2, -0.1, -math.pi + 0.05, 1.5])  # the third is +0.1 the short way
    dy, p, cl, mu = _at(plant, 30.0, psi, 0.0, 30.0, psic)
    np.testing.assert_allclose(mu, [0.3, -0.15, 0.15, vehicle.bank_max_rad], rtol=1e-9)
    dy, p, cl, mu = _at(plant, 30.0, psi, 0.0, 30.0, np.array([-0.2, 0.1, math.pi - 0.15, -1.5]))
    np.testing.assert_allclose(mu, [-0.3, 0.15, -0.15, -vehicle.bank_max_rad], rtol=1e-9)
    np.testing.assert_allclose(dy[2], 0.0, atol=1e-14)


def test_bank_schedule_is_the_stall_protected_limit(vehicle, rho):
    """bank_limit_schedule (cl_lim_frac, margin): μ_lim = min(μ_max, acos(W/(q̄ S cl_lim_frac
    C_Lmax)) − margin), at least 0; at 21 m/s (q̄ S cl_lim_frac C_Lmax < W, though C_Lmax alone
    would allow 28°) wings level, at 23 m/s the stall bank binds (below the C_Lmax bank), at
    38 m/s μ_max."""
    frac, margin = 0.8, 0.05
    plant = _plant(vehicle, rho, n=3, bank_limit_schedule=(frac, margin))
    v = np.array([21.0, 23.0, 38.0])
    dy, p, cl, mu = _at(plant, v, 0.0, 0.0, v, 1.5)
    qs = 0.5 * rho * v**2 * vehicle.wing_area_m2
    w = vehicle.mass_kg * plant.norm.g_mps2
    lim = np.minimum(vehicle.bank_max_rad, np.arccos(np.minimum(1.0, w / (qs * frac * vehicle.cl_max))) - margin)
    lim = np.maximum(lim, 0.0)
    assert lim[0] == 0.0 and 0.0 < lim[1] < vehicle.bank_max_rad - 0.1 and lim[2] == vehicle.bank_max_rad
    assert math.acos(w / (qs[0] * vehicle.cl_max)) > math.radians(25.0)
    np.testing.assert_allclose(mu, lim, rtol=1e-9, atol=1e-15)
    # no margin is allowed; below the speed where q̄ S cl_lim_frac C_Lmax = W no bank at all
    # (acos(1) = 0 exactly), above it the stall bank itself
    no_margin = _plant(vehicle, rho, n=2, bank_limit_schedule=(frac, 0.0))
    dy, p, cl, mu = _at(no_margin, v[:2], 0.0, 0.0, v[:2], 1.5)
    assert mu[0] == 0.0
    assert mu[1] == pytest.approx(math.acos(w / (qs[1] * frac * vehicle.cl_max)), rel=1e-9)
    for bad in ((0.0, 0.05), (0.8, -0.01)):
        with pytest.raises(ValueError, match="cl_lim_frac > 0 and margin >= 0"):
            _plant(vehicle, rho, bank_limit_schedule=bad)


def test_propeller_efficiency_table_is_interpolated_and_held(vehicle, rho):
    """η(V) from a table: linear between the points, held beyond them; shaft power = T·V/η(V)
    and the shaft energy its integral, the thrust power and the dynamics unchanged."""
    table = ([15.0, 40.0], [0.6, 0.85])
    speeds = np.array([10.0, 25.0, 30.0, 45.0])
    plain = _plant(vehicle, rho, n=4)
    prop = _plant(vehicle, rho, n=4, propeller_efficiency=table)
    for p in (plain, prop):
        p.reset(_ic(4, speeds))
    rec = prop.record()
    np.testing.assert_allclose(rec["prop_efficiency"], [0.6, 0.7, 0.75, 0.85], rtol=1e-12)
    np.testing.assert_allclose(
        rec["shaft_power_w"], rec["thrust_power_w"] / rec["prop_efficiency"], rtol=1e-12
    )
    np.testing.assert_array_equal(plain.record()["prop_efficiency"], 1.0)
    for p in (plain, prop):
        p.reset(_ic(4, speeds[1:3].repeat(2)))
        p.advance(4.0)
    np.testing.assert_array_equal(prop.thrust_energy_j(), plain.thrust_energy_j())
    np.testing.assert_allclose(
        prop.shaft_energy_j(), prop.thrust_energy_j() / [0.7, 0.7, 0.75, 0.75], rtol=1e-12
    )
    np.testing.assert_array_equal(plain.shaft_energy_j(), plain.thrust_energy_j())
    # a callable η(V) of the true airspeed (m/s)
    fn = _plant(vehicle, rho, n=1, propeller_efficiency=lambda v: 0.5 + v / 100.0)
    fn.reset(_ic(1, 30.0))
    assert fn.record()["prop_efficiency"][0] == pytest.approx(0.8, rel=1e-12)


@pytest.mark.parametrize(
    ("table", "match"),
    [(([15.0, 40.0], [0.6]), "two equal-length 1-D"), (([[15.0, 40.0]], [[0.6, 0.7]]), "two equal-length 1-D"),
     (([], []), "two equal-length 1-D"), (([40.0, 15.0], [0.6, 0.7]), "airspeeds must increase"),
     (([15.0, 15.0], [0.6, 0.7]), "airspeeds must increase"), (([15.0, 40.0], [0.0, 0.7]), "in \\(0, 1\\]"),
     (([15.0, 40.0], [0.6, 1.01]), "in \\(0, 1\\]")],
)  # fmt: skip
def test_bad_efficiency_table_is_refused(vehicle, rho, table, match):
    with pytest.raises(ValueError, match=match) as err:
        _plant(vehicle, rho, propeller_efficiency=table)
    assert str(err.value) in EFFICIENCY_TABLE_ERRORS  # the whole message, nothing around it
    _plant(vehicle, rho, propeller_efficiency=([15.0, 40.0], [0.6, 1.0]))  # η = 1 is allowed


EFFICIENCY_TABLE_ERRORS = (
    "propeller_efficiency table: expected two equal-length 1-D sequences",
    "propeller_efficiency table: airspeeds must increase and efficiencies be in (0, 1]",
)


def test_efficiency_table_points_may_be_close(vehicle, rho):
    """Airspeeds need only increase: points 0.5 m/s apart are a valid table, interpolated."""
    plant = _plant(vehicle, rho, n=2, propeller_efficiency=([24.0, 24.5, 25.0], [0.6, 0.7, 0.9]))
    plant.reset(_ic(2, np.array([24.25, 24.75])))
    np.testing.assert_allclose(plant.record()["prop_efficiency"], [0.65, 0.8], rtol=1e-12)


def test_contract_errors(vehicle, rho):
    with pytest.raises(ValueError, match="^step_s must be positive$"):
        PointMassPlant(1, ConstantWind(0.0), vehicle, rho, 0.0)
    with pytest.raises(ValueError, match="backend must be auto, numpy or compiled, got 'fast'"):
        _plant(vehicle, rho, backend="fast")
    plant = _plant(vehicle, rho, n=2)
    with pytest.raises(ValueError, match="initial conditions for 3 flights, plant has 2"):
        plant.reset(_ic(3, 25.0))
    plant.reset(_ic(2, 25.0))
    for bad in (0.3, -0.2):
        with pytest.raises(ValueError, match="not a whole number of 0.2 s steps"):
            plant.advance(bad)
    plant.advance(0.0)
    plant.advance(0.4)
    assert plant.state().t_s == pytest.approx([0.4, 0.4], rel=1e-12)


def test_long_advance_tolerates_round_off_relative_to_the_duration(vehicle, rho, v_star):
    """The whole-steps check is relative to the duration: 800 s of 2 s steps off by 1e-12 of the
    duration (8e-10 s, round-off of a summed time) is flown (400 steps of level trim), while a
    tenth of a step off is refused."""
    plant = PointMassPlant(1, ConstantWind(0.0), vehicle, rho, 2.0, backend="numpy")
    plant.reset(_ic(1, v_star))
    plant.advance(800.0 * (1.0 + 1e-12))
    assert plant.state().t_s[0] == pytest.approx(800.0, rel=1e-12)
    assert plant.state().x_east_m[0] == pytest.approx(0.0, abs=1e-6)
    assert plant.state().y_north_m[0] == pytest.approx(v_star * 800.0, rel=1e-9)
    with pytest.raises(ValueError, match="not a whole number of 2.0 s steps"):
        plant.advance(800.2)


def test_characteristic_speed_sets_the_normalization_not_the_flight(vehicle, rho):
    """V_n = 20 m/s instead of V*: the plant normalizes with 20 m/s, and a turning, accelerating
    flight in the sinusoidal wind is the same in SI (to round-off)."""
    out = []
    for vn in (None, 20.0):
        p = _plant(vehicle, rho, WIND, 2, characteristic_speed_mps=vn)
        p.reset(_ic(2, np.array([24.0, 28.0]), np.array([0.2, -2.0]), 30.0, -40.0))
        p.command(np.array([27.0, 25.0]), np.array([0.9, -2.6]), 0.0)
        p.advance(6.0)
        s = p.state()
        out.append((p.norm.v_n_mps, np.stack([s.x_east_m, s.y_north_m, s.airspeed_mps, s.heading_rad]),
                    p.thrust_energy_j()))  # fmt: skip
    assert out[0][0] == pytest.approx(vehicle.endurance_speed_mps(rho), rel=1e-12) and out[1][0] == 20.0
    np.testing.assert_allclose(out[1][1], out[0][1], rtol=1e-9)
    np.testing.assert_allclose(out[1][2], out[0][2], rtol=1e-9)


def test_state_in_an_unsteady_general_field_banks_as_the_record(vehicle, rho):
    """state() evaluates the laws at the plant's time: in a field varying with t (∂W/∂t enters
    the bank through the wind-rate terms) its bank is the record's."""
    from tests.test_pointmass import LinearWind

    plant = _plant(vehicle, rho, LinearWind(), 2)
    plant.reset(_ic(2, 25.0, np.array([0.4, -1.0]), np.array([30.0, -20.0]), np.array([10.0, 40.0]), 200.0))
    plant.command(25.0, np.array([0.6, -1.2]), 200.0)
    plant.advance(2.0)
    s, rec = plant.state(), plant.record()
    assert s.t_s == pytest.approx([2.0, 2.0], rel=1e-12)
    np.testing.assert_allclose(np.degrees(s.bank_rad), rec["bank_deg"], rtol=1e-12)
    assert np.all(np.abs(s.bank_rad) > 1e-3)


def test_numpy_backend_is_the_rk4_reference_in_the_papers_wind(vehicle, rho):
    """``backend="numpy"`` in the sinusoidal family (which the kernel could fly) integrates with
    the numpy RK4 itself: one step of ``advance`` is bitwise one ``_rk4`` step of the laws (the
    compiled kernel agrees only to round-off)."""
    plant = _plant(vehicle, rho, WIND, 2, backend="numpy")
    plant.reset(_ic(2, 23.0, np.array([0.0, 1.0])))
    plant.command(25.0, np.array([1.5, -0.5]), 0.0)
    y0 = plant._y.copy()
    plant.advance(0.2)
    np.testing.assert_array_equal(plant._y, plant._rk4(y0, 0.0, plant._h))


def test_auto_falls_back_to_numpy_without_the_kernel(vehicle, rho, monkeypatch):
    """Without numba (the kernel module cannot be imported) ``auto`` flies the numpy model and
    ``compiled`` fails with the ImportError."""
    import sys

    import harness.plants.pointmass as pkg

    ref = _plant(vehicle, rho, WIND, 2)
    monkeypatch.delattr(pkg, "kernel", raising=False)
    monkeypatch.setitem(sys.modules, "harness.plants.pointmass.kernel", None)
    with pytest.raises(ImportError):
        _plant(vehicle, rho, WIND, 2, backend="compiled")
    auto = _plant(vehicle, rho, WIND, 2, backend="auto")
    for p in (auto, ref):
        p.reset(_ic(2, 23.0, np.array([0.0, 1.0])))
        p.command(25.0, np.array([1.5, -0.5]), 0.0)
        p.advance(2.0)
    np.testing.assert_array_equal(auto._y, ref._y)


def test_health_names_what_went_wrong(vehicle, rho):
    plant = _plant(vehicle, rho, n=4)
    plant.reset(_ic(4, 25.0))
    plant._y[0, 1] = 0.0
    plant._y[3, 2] = np.nan
    plant._y[0, 3] = -0.1
    ok, reasons = plant.health()
    assert ok.tolist() == [True, False, False, False]
    assert reasons == ["", "airspeed <= 0", "NaN state", "airspeed <= 0"]


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_record_and_state_in_si(vehicle, rho, backend):
    """After 3 s from (100 m, −50 m, 120 m) heading −0.5 rad in the sinusoidal wind: the record's
    columns are the state in SI, the wind at the aircraft, the commands, throttle = P/P_max."""
    if backend == "compiled":
        pytest.importorskip("numba")
    n = 2
    plant = _plant(vehicle, rho, WIND, n, backend=backend)
    plant.reset(_ic(n, np.array([24.0, 28.0]), -0.5, 100.0, -50.0, 120.0))
    plant.command(np.array([25.0, 27.0]), np.array([-0.4, -0.7]), np.array([120.0, 130.0]))
    plant.advance(3.0)
    rec, s = plant.record(), plant.state()
    assert tuple(rec) == HISTORY_COLUMNS
    L, vn = plant.norm.length_m, plant.norm.v_n_mps
    y = plant._y
    np.testing.assert_allclose(rec["t_s"], 3.0, rtol=1e-12)
    np.testing.assert_allclose(s.t_s, 3.0, rtol=1e-12)
    for col, ref in (
        ("x_east_m", y[3] * L),
        ("y_north_m", y[4] * L),
        ("altitude_m", y[5] * L),
        ("airspeed_mps", y[0] * vn),
    ):
        np.testing.assert_allclose(rec[col], ref, rtol=1e-12)
        np.testing.assert_allclose(getattr(s, col), ref, rtol=1e-12)
    assert np.all(rec["x_east_m"] > 100.0 - 30.0 * 3) and np.all(np.abs(rec["altitude_m"] - 120.0) < 1e-9)
    np.testing.assert_allclose(rec["heading_deg"], np.degrees(y[1]) + 360.0, rtol=1e-12)  # in [0, 360)
    np.testing.assert_allclose(s.heading_rad, y[1], rtol=1e-12)
    np.testing.assert_allclose(rec["flight_path_deg"], np.degrees(y[2]), atol=1e-12)
    np.testing.assert_allclose(s.flight_path_rad, y[2], atol=1e-12)
    np.testing.assert_allclose(rec["bank_deg"], np.degrees(s.bank_rad), rtol=1e-12)
    assert np.all(rec["bank_deg"] != 0.0)
    w = WIND.velocity(rec["x_east_m"], rec["y_north_m"], rec["altitude_m"], 3.0)
    np.testing.assert_allclose(rec["wind_east_mps"], w[:, 0], rtol=1e-12)
    np.testing.assert_allclose(rec["wind_north_mps"], w[:, 1], rtol=1e-12)
    np.testing.assert_array_equal(rec["wind_up_mps"], 0.0)
    np.testing.assert_allclose(rec["throttle"], rec["thrust_power_w"] / vehicle.p_max_w, rtol=1e-12)
    np.testing.assert_array_equal(rec["shaft_power_w"], rec["thrust_power_w"])
    np.testing.assert_allclose(rec["airspeed_cmd_mps"], [25.0, 27.0], rtol=1e-12)
    np.testing.assert_allclose(rec["heading_cmd_deg"], np.degrees([-0.4, -0.7]) + 360.0, rtol=1e-12)
    np.testing.assert_array_equal(rec["altitude_cmd_m"], [120.0, 130.0])
    assert np.all(np.isnan(rec["alpha_deg"])) and np.all(rec["sideslip_deg"] == 0.0)
    assert np.all(rec["cl"] > 0) and np.all(rec["thrust_power_w"] > 0)


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_constant_wind_drifts_the_ground_track(vehicle, rho, v_star, backend):
    """Level straight flight at V* in a uniform 7 m/s wind toward 30°: the ground track is
    (V sin Ψ + W_x, V cos Ψ + W_y)·t and the record holds the wind."""
    if backend == "compiled":
        pytest.importorskip("numba")
    wind = ConstantWind(7.0, 30.0)
    plant = _plant(vehicle, rho, wind, 2, backend=backend)
    heads = np.array([0.3, 2.0])
    plant.reset(_ic(2, v_star, heads, 10.0, 20.0))
    plant.advance(10.0)
    s, rec = plant.state(), plant.record()
    wx, wy = 7.0 * math.sin(math.radians(30.0)), 7.0 * math.cos(math.radians(30.0))
    np.testing.assert_allclose(s.x_east_m, 10.0 + (v_star * np.sin(heads) + wx) * 10.0, rtol=1e-12)
    np.testing.assert_allclose(s.y_north_m, 20.0 + (v_star * np.cos(heads) + wy) * 10.0, rtol=1e-12)
    np.testing.assert_allclose(rec["wind_east_mps"], wx, rtol=1e-12)
    np.testing.assert_allclose(rec["wind_north_mps"], wy, rtol=1e-12)
    np.testing.assert_array_equal(rec["wind_up_mps"], 0.0)
    np.testing.assert_allclose(s.altitude_m, 0.0, atol=1e-9)
    # trim power in a uniform wind is the still-air level power (no wind-rate term)
    np.testing.assert_allclose(plant.thrust_energy_j() / 10.0, vehicle.level_power_w(v_star, rho), rtol=1e-9)


def test_commands_broadcast_to_every_flight(vehicle, rho):
    plant = _plant(vehicle, rho, n=3)
    plant.reset(_ic(3, 25.0))
    plant.command(27.0, 0.2, 50.0)
    rec = plant.record()
    np.testing.assert_allclose(rec["airspeed_cmd_mps"], 27.0, rtol=1e-12)
    np.testing.assert_allclose(rec["heading_cmd_deg"], math.degrees(0.2), rtol=1e-12)
    np.testing.assert_array_equal(rec["altitude_cmd_m"], 50.0)
    plant.reset(_ic(3, 25.0, 0.1, altitude=80.0))  # reset holds the initial state as the command
    rec = plant.record()
    np.testing.assert_allclose(rec["airspeed_cmd_mps"], 25.0, rtol=1e-12)
    np.testing.assert_allclose(rec["heading_cmd_deg"], math.degrees(0.1), rtol=1e-12)
    np.testing.assert_array_equal(rec["altitude_cmd_m"], 80.0)


def test_record_holds_the_3d_wind_of_a_general_field(vehicle, rho):
    """A field varying with x, y, h and t (vertical wind included): the record's wind columns are
    the field at the aircraft and time, and the vertical wind moves the aircraft (h' = V sin γ + W_h)."""
    from tests.test_pointmass import LinearWind

    wind = LinearWind()
    plant = _plant(vehicle, rho, wind, 2)
    plant.reset(_ic(2, 25.0, np.array([0.4, -1.0]), np.array([30.0, -20.0]), np.array([10.0, 40.0]), 200.0))
    plant.advance(2.0)
    rec = plant.record()
    w = wind.velocity(rec["x_east_m"], rec["y_north_m"], rec["altitude_m"], rec["t_s"])
    for j, col in enumerate(("wind_east_mps", "wind_north_mps", "wind_up_mps")):
        np.testing.assert_allclose(rec[col], w[:, j], rtol=1e-12)
    assert np.all(rec["wind_up_mps"] > 0.3) and np.all(rec["altitude_m"] > 200.5)


def test_clmin_with_no_lift_direction_flies_wings_level(vehicle, rho):
    """(3) C_Lmin = 0.7 when the laws ask for no lift at all (pulled nose-down, N_v = 0): C_L =
    C_Lmin, wings level, γ' = (ρ̄V̄²C_Lmin − cos γ)/V̄; and with less lift than weight (γ = 0.02:
    N_v < 1) the lift is scaled up to C_Lmin keeping the bank."""
    veh = dataclasses.replace(vehicle, cl_min=0.7)
    gam, psic = np.array([0.5, 0.02]), np.array([0.0, 0.02])
    gains = (0.5, 0.5, 5.0)
    dy, p, cl, mu = _at(_plant(veh, rho, n=2, tracking_gains_per_s=gains), 40.0, 0.0, gam, 40.0, psic)
    _, _, cl0, mu0 = _at(_plant(vehicle, rho, n=2, tracking_gains_per_s=gains), 40.0, 0.0, gam, 40.0, psic)
    norm = _plant(veh, rho).norm
    vb = 40.0 / norm.v_n_mps
    q = norm.rho_bar * vb**2
    assert cl == pytest.approx([0.7, 0.7], rel=1e-12)
    assert cl0[0] == 0.0 and 0.0 < cl0[1] < 0.7
    assert mu[0] == 0.0 and mu[1] > 0.0 and mu[1] == pytest.approx(mu0[1], rel=1e-12)
    assert dy[2, 0] == pytest.approx((q * 0.7 - math.cos(0.5)) / vb, rel=1e-12)


def test_gravity_enters_the_normalization(vehicle, rho):
    """Trim power at g = 9.70 m/s² is the level power of the polar at that g (W = m g)."""
    for g in (9.70, 9.80665):
        plant = _plant(vehicle, rho, gravity_mps2=g)
        plant.reset(_ic(1, 24.0))
        plant.advance(4.0)
        assert plant.thrust_energy_j()[0] / 4.0 == pytest.approx(vehicle.level_power_w(24.0, rho, g), rel=1e-9)


def test_rk4_converges_at_fourth_order_in_an_unsteady_3d_wind(vehicle, rho):
    """Halving the step in a wind varying with x, y, h and t (turning, changing speed): the
    state's change shrinks 16-fold (RK4, error ∝ h⁴; a stage at the wrong time or with the wrong
    weight is first or second order)."""
    from tests.test_pointmass import LinearWind

    out = []
    for step in (0.4, 0.2, 0.1):
        p = PointMassPlant(2, LinearWind(), vehicle, rho, step, backend="numpy")
        p.reset(_ic(2, 25.0, np.array([0.3, -2.0]), 0.0, 0.0, 100.0))
        p.command(np.array([26.0, 24.0]), np.array([0.4, -2.1]), 100.0)  # no limit binds: smooth
        p.advance(8.0)
        out.append(p._y.copy())
    d1, d2 = np.abs(out[0] - out[1]).max(), np.abs(out[1] - out[2]).max()
    assert d1 > 1e-9 and 10.0 < d1 / d2 < 24.0


@pytest.mark.parametrize(
    "traits",
    [{"bank_limit_schedule": (0.8, 0.05)}, {"propeller_efficiency": ([15.0, 40.0], [0.6, 0.8])},
     {"heading_bank_gain": 1.0}, {"energy_budget": True}],
    ids=["schedule", "propeller", "heading-loop", "budget"],
)  # fmt: skip
def test_traits_fly_the_numpy_model_under_auto(vehicle, rho, traits):
    """The compiled kernel has none of the 6-DOF traits nor the budget: with ``backend="auto"``
    a plant with one flies bitwise what the numpy backend flies."""
    out = []
    for backend in ("auto", "numpy"):
        p = _plant(vehicle, rho, WIND, 2, backend=backend, **traits)
        p.reset(_ic(2, 23.0, np.array([0.0, 1.0])))
        p.command(25.0, np.array([1.5, -0.5]), 0.0)
        p.advance(4.0)
        out.append((p._y.copy(), p.record()["bank_deg"]))
    np.testing.assert_array_equal(out[0][0], out[1][0])
    np.testing.assert_array_equal(out[0][1], out[1][1])


def test_compiled_backend_refuses_a_general_field(vehicle, rho):
    from tests.test_pointmass import LinearWind

    with pytest.raises(ValueError, match="the compiled backend flies the sinusoidal family only, not LinearWind"):
        _plant(vehicle, rho, LinearWind(), backend="compiled")


def test_propeller_with_the_budget_keeps_both_rows(vehicle, rho):
    """Shaft energy and the budget together (their rows follow each other): shaft = thrust/η and
    the budget's terms are those of the flight without the propeller."""
    table = ([15.0, 40.0], [0.7, 0.7])
    both = _plant(vehicle, rho, n=1, propeller_efficiency=table, energy_budget=True)
    plain = _plant(vehicle, rho, n=1, energy_budget=True)
    for p in (both, plain):
        p.reset(_ic(1, 26.0))
        p.command(27.0, 0.5, 0.0)
        p.advance(4.0)
    assert both.shaft_energy_j()[0] == pytest.approx(both.thrust_energy_j()[0] / 0.7, rel=1e-12)
    b, b0 = both.energy_budget_j(), plain.energy_budget_j()
    for k in b0:
        np.testing.assert_array_equal(b[k], b0[k])
    one = _plant(vehicle, rho, propeller_efficiency=([20.0], [0.7]))  # a one-point table: η constant
    one.reset(_ic(1, 30.0))
    assert one.record()["prop_efficiency"][0] == 0.7


def test_budget_drag_terms_at_trim_are_the_polar(vehicle, rho, v_star):
    """Level trim at V* for 4 s: parasitic = ½ρV³S C_D0·t, induced = ½ρV³S K C_L²·t with
    C_L = W/(½ρV²S) (at V*, the minimum-power speed, induced = 3 × parasitic); no other term."""
    plant = _plant(vehicle, rho, energy_budget=True)
    plant.reset(_ic(1, v_star))
    plant.advance(4.0)
    b = plant.energy_budget_j()
    qs = 0.5 * rho * v_star**2 * vehicle.wing_area_m2
    cl = vehicle.weight_n() / qs
    assert b["parasitic_drag"][0] == pytest.approx(qs * v_star * vehicle.cd0 * 4.0, rel=1e-9)
    assert b["induced_drag"][0] == pytest.approx(qs * v_star * vehicle.k_induced * cl**2 * 4.0, rel=1e-9)
    assert b["induced_drag"][0] == pytest.approx(3.0 * b["parasitic_drag"][0], rel=1e-9)
    for k in ("kinetic_energy", "potential_energy", "wind_work", "other_drag", "thrust_misalignment", "coriolis"):
        assert b[k][0] == pytest.approx(0.0, abs=1e-9)
    assert b["thrust"][0] == pytest.approx(vehicle.level_power_w(v_star, rho) * 4.0, rel=1e-9)
