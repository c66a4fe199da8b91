"""The loop's bookkeeping: FlightLedger (how each flight is judged at an update and what a failed
flight keeps), angle wrapping, history sub-steps and the time history of fly_guided.

The ledger tests use a scripted plant (a table of states per update): the ledger's job is the
bookkeeping of whatever a plant reports; the physics of real plants is tested elsewhere.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from harness.flight.loop import FlightLedger
from harness.plants.contract import InitialConditions, PlantState

H0 = np.array([100.0, 100.0, 200.0, 100.0])
V0 = np.array([22.0, 22.0, 25.0, 22.0])


class ScriptedPlant:
    """Reports update k's row of each script: altitude, airspeed, energy, health."""

    def __init__(self, altitude, airspeed, energy, ok, why):
        self.altitude, self.airspeed, self.energy = (np.asarray(a, float) for a in (altitude, airspeed, energy))
        self.ok, self.why, self.k = np.asarray(ok, bool), why, 0

    def health(self):
        return self.ok[self.k].copy(), list(self.why[self.k])

    def state(self):
        n = self.altitude.shape[1]
        z = np.zeros(n)
        return PlantState(np.full(n, 10.0 * (self.k + 1)), z, z, self.altitude[self.k].copy(),
                          self.airspeed[self.k].copy(), z, z, z)  # fmt: skip

    def thrust_energy_j(self):
        return self.energy[self.k].copy()

    def shaft_energy_j(self):
        return 2.0 * self.energy[self.k]

    def energy_budget_j(self):
        return None  # no budget integrated (the Plant contract's default)


def _fly():
    # flight 0 healthy; 1 leaves the ±50 m band at update 1; 2 reports a stall at update 1;
    # 3 has a NaN airspeed at update 2
    altitude = [[101.0, 120.0, 201.0, 99.0], [102.0, 160.0, 202.0, 98.0], [103.0, 170.0, 203.0, 97.0]]
    airspeed = [[22.5, 22.0, 25.0, 22.0], [23.0, 21.0, 24.0, 22.0], [23.5, 20.0, 23.0, math.nan]]
    energy = [[1e4, 1e4, 2e4, 1e4], [2e4, 2.1e4, 4e4, 2e4], [3e4, 3.3e4, 6e4, 3e4]]
    ok = [[True] * 4, [True, True, False, True], [True, True, False, True]]
    why = [[""] * 4, ["", "", "stall", ""], ["", "", "stall again", ""]]
    plant = ScriptedPlant(altitude, airspeed, energy, ok, why)
    ledger = FlightLedger(H0, 50.0)
    for k in range(3):
        plant.k = k
        s = ledger.latch(plant, 10.0 * (k + 1))
        assert np.array_equal(s.altitude_m, plant.altitude[k])  # the state it judged on
    return ledger


def test_reasons_name_the_check_and_the_time():
    ledger = _fly()
    assert ledger.alive.tolist() == [True, False, False, False]
    assert ledger.reason[0] == ""
    assert ledger.reason[1] == "altitude +60.0 m outside the ±50 m band (found at t=20.0 s)"
    assert ledger.reason[2] == "stall (found at t=20.0 s)"  # the first reason is kept
    assert ledger.reason[3] == "NaN state (found at t=30.0 s)"


def test_a_failed_flight_stops_accumulating():
    ledger = _fly()
    # values of the update at which the failure was found, not of later updates
    np.testing.assert_array_equal(ledger.flown_s, [30.0, 20.0, 20.0, 30.0])
    np.testing.assert_array_equal(ledger.thrust_energy_j, [3e4, 2.1e4, 4e4, 3e4])
    np.testing.assert_array_equal(ledger.shaft_energy_j, [6e4, 4.2e4, 8e4, 6e4])
    np.testing.assert_array_equal(ledger.final_altitude_m[:3], [103.0, 160.0, 202.0])
    np.testing.assert_array_equal(ledger.final_airspeed_mps[:3], [23.5, 21.0, 24.0])


def test_result_means_and_budget():
    ledger = _fly()
    init = InitialConditions.broadcast(4, x_east_m=0.0, y_north_m=0.0, altitude_m=H0, airspeed_mps=V0,
                                       heading_rad=np.radians([-10.0, 0.0, 370.0, 90.0]))  # fmt: skip
    m, g, tf = 20.0, 9.7, 30.0
    res = ledger.result(np.array(["reference", "heading", "both", "airspeed"]), init, tf, m, g, pd.DataFrame(), None)
    assert res.status.tolist() == ["ok", "failed", "failed", "failed"]
    np.testing.assert_allclose(res.initial_heading_deg, [350.0, 0.0, 10.0, 90.0], atol=1e-12)
    assert res.mean_power_w[0] == 3e4 / tf and np.isnan(res.mean_power_w[1:]).all()
    assert res.shaft_mean_power_w[0] == 6e4 / tf and np.isnan(res.shaft_mean_power_w[1:]).all()
    np.testing.assert_array_equal(res.thrust_energy_j, [3e4, 2.1e4, 4e4, 3e4])
    np.testing.assert_array_equal(res.shaft_energy_j, [6e4, 4.2e4, 8e4, 6e4])
    dh, v = 3.0, 23.5
    assert res.energy_corrected_mean_power_w[0] == pytest.approx((3e4 - m * g * dh - 0.5 * m * (v**2 - 22.0**2)) / tf)
    assert np.isnan(res.energy_corrected_mean_power_w[1:]).all()
    np.testing.assert_allclose(res.altitude_change_m[:3], [3.0, 60.0, 2.0])
    np.testing.assert_allclose(res.airspeed_change_mps[:3], [1.5, -1.0, -1.0])
    assert res.reason[1].startswith("altitude +60.0 m") and res.flown_s[1] == 20.0
    frame = res.to_frame()
    assert frame.strategy.tolist() == ["reference", "heading", "both", "airspeed"]
    assert frame.status.tolist() == res.status.tolist()


class BudgetedPlant(ScriptedPlant):
    """A scripted plant that also integrates an energy budget: term j of flight i at update k is
    (k + 1)·(i + 1)·10^j J, a value that changes at every update."""

    def energy_budget_j(self):
        from harness.plants.contract import BUDGET_TERMS

        n = self.altitude.shape[1]
        return {t: [(self.k + 1.0) * (i + 1) * 10.0**j for i in range(n)] for j, t in enumerate(BUDGET_TERMS)}


def test_budget_is_latched_at_the_last_healthy_update_and_reported_as_mean_powers():
    from harness.plants.contract import BUDGET_TERMS

    altitude = [[101.0, 120.0, 201.0, 99.0], [102.0, 160.0, 202.0, 98.0], [103.0, 170.0, 203.0, 97.0]]
    airspeed = [[22.5, 22.0, 25.0, 22.0], [23.0, 21.0, 24.0, 22.0], [23.5, 20.0, 23.0, math.nan]]
    energy = [[1e4] * 4, [2e4] * 4, [3e4] * 4]
    plant = BudgetedPlant(altitude, airspeed, energy, [[True] * 4] * 3, [[""] * 4] * 3)
    ledger = FlightLedger(H0, 50.0)
    for k in range(3):
        plant.k = k
        ledger.latch(plant, 10.0 * (k + 1))
    assert ledger.alive.tolist() == [True, False, True, False]  # 1 leaves the band at update 1, 3 NaN at 2
    last = np.array([3.0, 2.0, 3.0, 3.0])  # the update (1-based) each flight was last judged on
    budget = ledger.energy_budget_j
    assert budget is not None and list(budget) == list(BUDGET_TERMS)
    for j, t in enumerate(BUDGET_TERMS):
        np.testing.assert_array_equal(budget[t], last * np.arange(1, 5) * 10.0**j, err_msg=t)
        assert budget[t].dtype == float
    init = InitialConditions.broadcast(4, x_east_m=0.0, y_north_m=0.0, altitude_m=H0, airspeed_mps=V0,
                                       heading_rad=0.0)  # fmt: skip
    tf = 30.0
    res = ledger.result(np.array(["reference"] * 4), init, tf, 20.0, 9.7, pd.DataFrame(), None)
    assert res.final_time_s == tf
    frame = res.budget_frame()
    assert frame is not None
    for j, t in enumerate(BUDGET_TERMS):  # J / t_f for the healthy flights, NaN for the failed ones
        np.testing.assert_allclose(frame[f"{t}_w"].to_numpy()[[0, 2]], np.array([3.0, 9.0]) * 10.0**j / tf, rtol=1e-14)
        assert frame[f"{t}_w"].isna().tolist() == [False, True, False, True]


def test_altitude_band_edges_are_inside():
    plant = ScriptedPlant([[150.0, 50.0, 150.01, 49.99]], [[22.0] * 4], [[1.0] * 4], [[True] * 4], [[""] * 4])
    ledger = FlightLedger(np.full(4, 100.0), 50.0)
    ledger.latch(plant, 10.0)
    assert ledger.alive.tolist() == [True, True, False, False]
    assert ledger.reason[3] == "altitude -50.0 m outside the ±50 m band (found at t=10.0 s)"


# ------------------------------------------------------------------ the loop's helpers


def test_wrap_is_minus_pi_to_pi_and_congruent():
    from harness.guidance.contract import wrap_angle as _wrap

    a = np.linspace(-4 * math.pi, 4 * math.pi, 1001)
    w = _wrap(a)
    assert np.all(w >= -math.pi) and np.all(w < math.pi)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)


def test_substeps_divide_the_update_into_whole_plant_steps():
    from harness.flight.loop import _substeps

    assert _substeps(10.0, None, 0.5) is None
    assert _substeps(10.0, 2.5, 0.5) == (2.5, 4)
    assert _substeps(10.0, 3.0, 0.5) == (5.0, 2)  # 3.33 s is not whole steps: snapped to 5 s
    assert _substeps(10.0, 20.0, 0.5) == (10.0, 1)
    assert _substeps(3.5, 1.0, 0.5) == (3.5, 1)  # 7 steps: only 1 chunk divides them
    assert _substeps(1.0, 0.3, 0.5) == (0.5, 2)  # 2 steps: one chunk a step
    assert _substeps(6.0, 3.0, 2.0) == (6.0, 1)  # 3 s is 1.5 steps: 3 steps have only 1 chunk


def test_sensor_ticks_divide_the_update_and_the_history():
    from harness.flight.loop import _sensor_ticks

    assert _sensor_ticks(10.0, 0.5, 0.1, None) == (20, 1)
    assert _sensor_ticks(10.0, 0.5, 0.1, (2.5, 4)) == (20, 5)
    assert _sensor_ticks(10.0, 0.1, 0.1, (10.0, 1)) == (100, 100)  # 10/0.1 is not exactly 100 in floats
    assert _sensor_ticks(3.0, 1.0, 0.5, (1.0, 3)) == (3, 1)
    with pytest.raises(ValueError, match=r"sensor period 0.3 s must divide the update interval 10 s and be a whole "
                                         r"number of plant steps \(0.1 s\)"):  # fmt: skip
        _sensor_ticks(10.0, 0.3, 0.1, None)
    with pytest.raises(ValueError, match="sensor period 0.25 s must divide"):  # 2.5 plant steps
        _sensor_ticks(10.0, 0.25, 0.1, None)
    with pytest.raises(ValueError, match="the history interval 2.5 s must be a multiple of the sensor period 1 s"):
        _sensor_ticks(10.0, 1.0, 0.1, (2.5, 4))
    with pytest.raises(ValueError, match="the history interval 0.5 s must be a multiple of the sensor period 1 s"):
        _sensor_ticks(10.0, 1.0, 0.1, (0.5, 20))


def test_history_rows_and_bad_adjust_from(vehicle, rho, v_star):
    from harness.environment.wind import SinusoidalWind
    from harness.flight.loop import LoopSettings, fly_guided
    from harness.guidance.contract import LawContext
    from harness.guidance.first_order import FirstOrderLaw, GuidanceSettings
    from harness.plants.contract import HISTORY_COLUMNS
    from harness.plants.pointmass.model import PointMassPlant

    n = 2
    plant = PointMassPlant(n, SinusoidalWind(), vehicle, rho, 0.5)
    law, context = FirstOrderLaw(), LawContext(GuidanceSettings(), vehicle, plant.norm)
    ic = InitialConditions.broadcast(n, x_east_m=0.0, y_north_m=0.0, altitude_m=0.0, airspeed_mps=v_star,
                                     heading_rad=np.array([0.3, 3.0]))  # fmt: skip
    res = fly_guided(plant, law, context, ["both", "heading"], ic, v_star, vehicle.mass_kg,
                     LoopSettings(updates=3, history_interval_s=2.5))  # fmt: skip
    h = res.history
    assert list(h.columns) == ["flight", *HISTORY_COLUMNS]
    assert len(h) == n * (3 * 4 + 1)
    np.testing.assert_allclose(np.sort(h[h.flight == 1].t_s), np.arange(13) * 2.5, atol=1e-9)
    assert len(res.updates) == n * 3 and res.updates["update"].tolist() == [0, 0, 1, 1, 2, 2]
    assert res.updates["t_s"].tolist() == [0.0, 0.0, 10.0, 10.0, 20.0, 20.0]
    assert list(res.updates.columns) == ["flight", "update", "t_s", "airspeed_mps", "heading_deg", "airspeed_cmd_mps",
                                         "heading_cmd_deg", "grad_airspeed", "grad_heading", "q2d_guarded"]  # fmt: skip
    assert (res.status == "ok").all() and (res.flown_s == 30.0).all()
    none = fly_guided(plant, law, context, ["both", "heading"], ic, v_star, vehicle.mass_kg, LoopSettings(updates=1))
    assert none.history is None
    with pytest.raises(ValueError, match="adjust_from must be 'state' or 'command', got 'previous'"):
        fly_guided(plant, law, LawContext(GuidanceSettings(), vehicle, plant.norm, "previous"), "both", ic, v_star,
                   vehicle.mass_kg, LoopSettings())  # fmt: skip


def test_law_sees_the_wind_at_the_aircrafts_position_altitude_and_time(vehicle, rho, v_star):
    """In a wind that varies with x, y, h and t (every Jacobian entry and ∂W/∂t non-zero), the
    observation at update k is the field sampled where the aircraft is (x, y, h) at t = k Δt;
    the altitude the plant is told to hold is the start altitude (the record's command)."""
    from harness.flight.loop import LoopSettings, fly_guided
    from harness.guidance.contract import LawContext
    from harness.guidance.first_order import FirstOrderLaw, GuidanceSettings
    from harness.plants.pointmass.model import PointMassPlant
    from tests.test_pointmass import LinearWind

    seen = []

    class Recording(FirstOrderLaw):
        def update(self, obs):
            seen.append(obs)
            return super().update(obs)

    wind = LinearWind()
    n, h0 = 2, np.array([300.0, 450.0])
    plant = PointMassPlant(n, wind, vehicle, rho, 0.5)
    context = LawContext(GuidanceSettings(), vehicle, plant.norm)
    ic = InitialConditions.broadcast(n, x_east_m=np.array([100.0, -50.0]), y_north_m=np.array([20.0, 70.0]),
                                     altitude_m=h0, airspeed_mps=v_star, heading_rad=np.array([0.3, 2.0]))  # fmt: skip
    res = fly_guided(plant, Recording(), context, ["both", "heading"], ic, v_star, vehicle.mass_kg,
                     LoopSettings(updates=3, history_interval_s=5.0))  # fmt: skip
    assert (res.status == "ok").all() and len(seen) == 3
    for k, obs in enumerate(seen):
        np.testing.assert_allclose(obs.t_s, 10.0 * k, atol=1e-9)
        assert np.all(np.abs(obs.altitude_m - h0) < 50.0)
        if k:  # W_h ≠ 0 and ∂W/∂t ≠ 0: the aircraft has left its start altitude, the field has changed
            assert np.all(np.abs(obs.altitude_m - h0) > 1.0)
        ref = wind.sample(obs.x_east_m, obs.y_north_m, obs.altitude_m, obs.t_s)
        np.testing.assert_allclose(obs.wind.velocity, ref.velocity, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(obs.wind.jacobian, ref.jacobian, rtol=1e-12)
        np.testing.assert_allclose(obs.wind.time_derivative, ref.time_derivative, rtol=1e-12)
    np.testing.assert_array_equal(res.history["altitude_cmd_m"], np.tile(h0, 7))
