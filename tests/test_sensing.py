"""Sensors and wind estimation in the loop: ideal sensors reproduce the paper's perfect
measurement exactly in still air; noisy sensors give the wind-error statistics the noise model predicts."""

import math

import numpy as np
import pandas as pd
import pytest

from harness.environment.wind import ConstantWind
from harness.flight.loop import LoopSettings, fly_guided
from harness.flight.sensing import ESTIMATION_COLUMNS, EstimatorSettings, Sensing, SensorModels
from harness.guidance.contract import LawContext
from harness.guidance.first_order import FirstOrderLaw, GuidanceSettings
from harness.names import STRATEGIES
from harness.plants.contract import HISTORY_COLUMNS, InitialConditions
from harness.plants.pointmass.model import PointMassPlant


def _fly(vehicle, rho, v_start, wind, heads, strategies, sensors=None, estimator=None, plant=None, updates=8,
         backend="auto"):  # fmt: skip
    strat = np.repeat(np.array(strategies), len(heads))
    hd = np.tile(heads, len(strategies))
    n = len(strat)
    plant = plant or PointMassPlant(n, wind, vehicle, rho, 0.1, backend=backend)
    law, context = FirstOrderLaw(), LawContext(GuidanceSettings(), vehicle, plant.norm)
    ic = InitialConditions.broadcast(n, x_east_m=0.0, y_north_m=0.0, altitude_m=0.0, airspeed_mps=v_start,
                                     heading_rad=np.radians(hd))  # fmt: skip
    sensing = None if sensors is None else Sensing(sensors, estimator or EstimatorSettings(), hd)
    return fly_guided(plant, law, context, strat, ic, v_start, vehicle.mass_kg, LoopSettings(updates=updates),
                      sensing=sensing)  # fmt: skip


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_ideal_sensors_in_still_air_give_exactly_the_perfect_measurement_results(vehicle, rho, v_star, backend):
    heads = np.arange(0.0, 360.0, 45.0)
    v0 = 0.9 * v_star + 3.0  # away from V*: the airspeed law acts even in still air
    still = ConstantWind(0.0)
    perfect = _fly(vehicle, rho, v0, still, heads, STRATEGIES, backend=backend)
    ideal = _fly(vehicle, rho, v0, still, heads, STRATEGIES, sensors=SensorModels(), backend=backend)
    pd.testing.assert_frame_equal(ideal.to_frame(), perfect.to_frame())  # bitwise
    cols = [c for c in perfect.updates.columns]
    pd.testing.assert_frame_equal(ideal.updates[cols], perfect.updates)
    assert (ideal.updates[list(ESTIMATION_COLUMNS)] == 0.0).all().all()
    assert perfect.to_frame().mean_power_w.std() > 0  # the flights differ: the comparison has teeth


def _predicted_fix_variance(m: SensorModels, v: float, psi: np.ndarray) -> np.ndarray:
    """Var of one fix's Ŵ (east, north, up) at heading ψ, level flight: Ŵ = v_GPS - V_m u(ψ_m, γ_m)."""
    sv, sV = m.gps_velocity_noise_mps, m.airspeed_noise_mps
    sp, sg = math.radians(m.heading_noise_deg), math.radians(m.flight_path_noise_deg)
    east = sv**2 + sV**2 * np.sin(psi) ** 2 + (v * sp) ** 2 * np.cos(psi) ** 2
    north = sv**2 + sV**2 * np.cos(psi) ** 2 + (v * sp) ** 2 * np.sin(psi) ** 2
    up = sv**2 + (v * sg) ** 2 + 0.0 * psi
    return np.stack([east, north, up], -1)


_EXPLICIT = dict(sample_rate_hz=10.0, airspeed_noise_mps=0.6, airspeed_bias_mps=0.8, airspeed_lag_s=0.2,
                 heading_noise_deg=2.0, flight_path_noise_deg=1.0, gps_rate_hz=5.0,
                 gps_velocity_noise_mps=0.3, gps_position_noise_m=2.0, gps_latency_s=0.2, seed=11)  # fmt: skip


@pytest.mark.parametrize("grade", [None, "typical", "poor"])
def test_noisy_wind_estimate_errors_match_the_noise_model(vehicle, rho, v_star, grade):
    """The explicit numbers, and each noisy grade of ``sensors.grade`` as shipped (the grade's
    numbers reach the flights unchanged: its statistics are asserted, not only its table)."""
    from harness.config.sensing import SensorsConfig

    m = SensorModels(**_EXPLICIT) if grade is None else SensorModels(**SensorsConfig(grade=grade, seed=11).values())
    est = EstimatorSettings(wind_window_s=2.0)
    heads = np.arange(0.0, 360.0, 30.0)
    res = _fly(vehicle, rho, v_star, ConstantWind(9.5, 90.0), heads, ["reference"], sensors=m, estimator=est,
               updates=40)  # fmt: skip
    assert (res.to_frame().status == "ok").all()
    u = res.updates[res.updates["update"] > 0]  # after the first window has filled
    psi = np.radians(u.heading_deg.to_numpy())
    fixes = round(est.wind_window_s * m.gps_rate_hz)  # the moving average's independent fixes
    pred_var = _predicted_fix_variance(m, v_star, psi) / fixes
    err = u[["wind_error_east_mps", "wind_error_north_mps", "wind_error_up_mps"]].to_numpy()
    # the biases: the autopilot holds the *measured* airspeed and heading, so the aircraft flies
    # V = V_m - b_V at ψ = ψ_m - b_ψ; Ŵ - W = V u(ψ) - V_m u(ψ_m), the noise averaging
    # cos(n) to exp(-σ²/2) (a pitot reading b too high puts -b along the heading into Ŵ)
    v_true = u.airspeed_mps.to_numpy()
    v_meas = v_true + m.airspeed_bias_mps
    psi_m = psi + math.radians(m.heading_bias_deg)
    shrink = math.exp(-0.5 * math.radians(m.heading_noise_deg) ** 2 - 0.5 * math.radians(m.flight_path_noise_deg) ** 2)
    bias = np.stack([v_true * np.sin(psi) - v_meas * shrink * np.sin(psi_m),
                     v_true * np.cos(psi) - v_meas * shrink * np.cos(psi_m), 0 * psi], -1)  # fmt: skip
    resid = err - bias
    # mean: within 4 standard errors of zero per heading (the bias turns with the heading, so a
    # mean over all headings would average it away); variance: ±20 % (468 samples per component)
    flight = np.arange(len(u)) % len(heads)  # the log stacks one row per flight per update
    for f in range(len(heads)):
        at = flight == f
        assert np.ptp(u.heading_deg.to_numpy()[at]) < 0.1  # the reference strategy holds its heading
        se = np.sqrt(pred_var[at].mean(axis=0) / at.sum())
        assert np.all(np.abs(resid[at].mean(axis=0)) < 4 * se), (f, resid[at].mean(axis=0), se)
    ratio = (resid**2).mean(axis=0) / pred_var.mean(axis=0)
    np.testing.assert_allclose(ratio, 1.0, atol=0.2)
    # the airspeed error is the bias plus the white noise (lag adds nothing in steady flight)
    assert u.airspeed_error_mps.mean() == pytest.approx(m.airspeed_bias_mps, abs=4 * m.airspeed_noise_mps / math.sqrt(len(u)))
    assert u.airspeed_error_mps.std() == pytest.approx(m.airspeed_noise_mps, rel=0.15)
    assert u.heading_error_deg.std() == pytest.approx(m.heading_noise_deg, rel=0.15)
    # constant wind: the true gradient is zero, the estimate is noise pulled to zero by the ridge
    # (without the ridge the cross-track slope over a ~2 m GPS scatter is ~7 times larger)
    g = u[["grad_error_xx_per_s", "grad_error_xy_per_s", "grad_error_yx_per_s", "grad_error_yy_per_s"]]
    assert np.sqrt((g.to_numpy() ** 2).mean()) < 0.5 * est.gradient_prior_per_s


def test_same_seed_same_noise_other_seed_other_noise(vehicle, rho, v_star):
    heads = np.array([0.0, 90.0])
    kw = dict(airspeed_noise_mps=0.5, gps_velocity_noise_mps=0.2)
    a = _fly(vehicle, rho, v_star, ConstantWind(5.0), heads, ["reference"], sensors=SensorModels(seed=1, **kw))
    b = _fly(vehicle, rho, v_star, ConstantWind(5.0), heads, ["reference"], sensors=SensorModels(seed=1, **kw))
    c = _fly(vehicle, rho, v_star, ConstantWind(5.0), heads, ["reference"], sensors=SensorModels(seed=2, **kw))
    pd.testing.assert_frame_equal(a.updates, b.updates)
    assert not np.allclose(a.updates.wind_error_east_mps, c.updates.wind_error_east_mps)


def test_ideal_sensors_in_a_gradient_field_give_the_law_estimates_not_the_truth(vehicle, rho, v_star):
    # the wind is estimated exactly up to the moving-average lag, but a straight path cannot see
    # the cross-track gradient: the law acts on the estimate, so the flights differ from perfect
    from harness.environment.wind import SinusoidalWind

    wind = SinusoidalWind(wavenumber_rad_per_m=2e-3)
    heads = np.arange(0.0, 360.0, 60.0)
    perfect = _fly(vehicle, rho, v_star, wind, heads, ["both"])
    ideal = _fly(vehicle, rho, v_star, wind, heads, ["both"], sensors=SensorModels())
    u = ideal.updates[ideal.updates["update"] > 0]
    assert u.airspeed_error_mps.abs().max() == 0.0 and u.heading_error_deg.abs().max() == 0.0
    # the 2 s moving average is centred ~1 s behind: |∇W| V_ground 1 s ≈ 4.8e-3 · 31 ≈ 0.15 m/s
    assert 0.01 < u.wind_error_east_mps.abs().max() < 0.25
    g = u[["grad_error_xx_per_s", "grad_error_xy_per_s"]].abs().to_numpy()
    assert g.max() > 1e-4  # |∇W| = 9.5 · 0.25 · 2e-3 ≈ 5e-3 /s: a part of it is not seen
    assert not np.array_equal(ideal.to_frame().mean_power_w, perfect.to_frame().mean_power_w)


def _ramp_states(t, accel):
    from harness.plants.contract import PlantState

    v = 20.0 + accel * t
    y = 20.0 * t + 0.5 * accel * t**2
    z = np.zeros(1)
    return PlantState(np.array([t]), z, np.array([y]), z, np.array([v]), z, z, z)


def test_gps_latency_and_pitot_lag_on_an_accelerating_flight():
    """Speed ramps at a = 0.5 m/s² heading north in still air: a fix ``L`` old sees the ground
    speed of L earlier, Ŵ_north = -a L; the first-order pitot lag trails the ramp by
    a dt / (exp(dt/τ) - 1) (the exact discretization's steady lag, ≈ a τ)."""
    a, period, latency, tau = 0.5, 0.1, 0.4, 0.3
    still = ConstantWind(0.0)
    s = Sensing(SensorModels(sample_rate_hz=10.0, gps_rate_hz=10.0, gps_latency_s=latency), EstimatorSettings(wind_window_s=0.1), np.zeros(1))
    for k in range(60):
        s.observe(_ramp_states(k * period, a), still)
    m = s.measure()
    assert m.wind.velocity[0, 1] == pytest.approx(-a * latency, rel=1e-9)
    s = Sensing(SensorModels(sample_rate_hz=10.0, airspeed_lag_s=tau), EstimatorSettings(), np.zeros(1))
    for k in range(200):
        s.observe(_ramp_states(k * period, a), still)
    lag = a * period / math.expm1(period / tau)
    assert s.measure().airspeed_mps[0] == pytest.approx(20.0 + a * 19.9 - lag, rel=1e-9)
    assert lag == pytest.approx(a * tau, rel=0.2)


def test_the_law_adjusts_from_the_measured_heading(vehicle, rho, v_star):
    # constant wind: no gradient, the heading step is 0, so the command is the base heading,
    # which is the measured one: the true heading plus the AHRS bias
    res = _fly(vehicle, rho, v_star, ConstantWind(9.5, 90.0), np.array([30.0, 200.0]), ["heading"],
               sensors=SensorModels(heading_bias_deg=5.0), updates=3)  # fmt: skip
    np.testing.assert_allclose(res.updates.heading_cmd_deg - res.updates.heading_deg, 5.0, atol=1e-3)
    # and the autopilot holds the *measured* heading at the command: the true heading stays put
    # (were the plant sent the biased command, it would turn 5 deg per update)
    np.testing.assert_allclose(res.updates.heading_deg, np.repeat([[30.0, 200.0]], 3, axis=0).ravel(), atol=1e-3)


# ------------------------------------------------------------------ what the loop hands on


class _RecordingLaw:
    """A wrapper satisfying the law contract: the wrapped law's commands, and every observation it was given."""

    def __init__(self, law):
        self.law, self.seen = law, []

    def reset(self, start):
        self.start = start
        self.law.reset(start)

    def update(self, obs):
        self.seen.append(obs)
        return self.law.update(obs)


class _CountingSensing(Sensing):
    """Sensing that also records the time of every sensor tick."""

    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.ticks_s: list[float] = []

    def observe(self, s, wind):
        self.ticks_s.append(float(s.t_s[0]))
        super().observe(s, wind)


class _CommandLog(PointMassPlant):
    """The point-mass plant, recording the altitude commands it is sent."""

    def command(self, airspeed_mps, heading_rad, altitude_m):
        self.altitude_commands = [*getattr(self, "altitude_commands", []), np.asarray(altitude_m, float).copy()]
        super().command(airspeed_mps, heading_rad, altitude_m)


@pytest.mark.parametrize("history_s", [None, 2.0])
def test_the_loop_gives_the_law_the_measurements_and_ticks_the_sensors_once_a_period(vehicle, rho, v_star, history_s):
    """The law is reset knowing the plant's wind field; with biased air data it sees V + b_V and
    ψ + b_ψ and the estimated wind, never the truth;
    the sensors tick exactly every period (ticks at k·period, the start included, none twice), the
    plant is commanded the start altitude, and the history keeps its own interval."""
    from harness.environment.wind import SinusoidalWind

    wind = SinusoidalWind(9.5, 90.0, 0.5, 0.5, 2e-3)
    heads, n, updates, dt, period = np.array([20.0, 200.0]), 2, 3, 10.0, 0.5
    plant = _CommandLog(n, wind, vehicle, rho, 0.1)
    law = _RecordingLaw(FirstOrderLaw())
    context = LawContext(GuidanceSettings(), vehicle, plant.norm)
    ic = InitialConditions.broadcast(n, x_east_m=0.0, y_north_m=0.0, altitude_m=150.0, airspeed_mps=v_star,
                                     heading_rad=np.radians(heads))  # fmt: skip
    sensing = _CountingSensing(SensorModels(sample_rate_hz=1 / period, gps_rate_hz=1 / period, airspeed_bias_mps=0.8,
                                            heading_bias_deg=5.0), EstimatorSettings(), heads)  # fmt: skip
    settings = LoopSettings(update_interval_s=dt, updates=updates, history_interval_s=history_s)
    res = fly_guided(plant, law, context, ["both", "both"], ic, v_star, vehicle.mass_kg, settings, sensing=sensing)

    assert law.start.wind is wind  # a model-based law knows the field the plant flies in
    np.testing.assert_allclose(sensing.ticks_s, np.arange(updates * dt / period + 1) * period, atol=1e-9)
    assert len(plant.altitude_commands) == updates
    assert all(np.array_equal(h, [150.0, 150.0]) for h in plant.altitude_commands)
    log = res.updates
    assert len(law.seen) == updates
    for k, obs in enumerate(law.seen):
        row = log[log["update"] == k]
        np.testing.assert_allclose(obs.airspeed_mps, row.airspeed_mps + 0.8, rtol=1e-12)
        np.testing.assert_allclose(np.degrees(np.mod(obs.heading_rad, 2 * math.pi)), np.mod(row.heading_deg + 5.0, 360.0),
                                   atol=1e-9)  # fmt: skip
        truth = wind.sample(obs.x_east_m, obs.y_north_m, obs.altitude_m, obs.t_s)
        np.testing.assert_allclose(obs.wind.velocity[:, 0] - truth.velocity[:, 0], row.wind_error_east_mps, atol=1e-12)
        assert np.all(np.abs(obs.wind.velocity[:, 0] - truth.velocity[:, 0]) > 0.05)  # the estimate, not the truth
    if history_s is None:
        assert res.history is None
    else:
        h = res.history
        assert list(h.columns) == ["flight", *HISTORY_COLUMNS]
        np.testing.assert_allclose(np.sort(h.t_s.unique()), np.arange(updates * dt / history_s + 1) * history_s, atol=1e-9)
        assert (h.groupby("flight").size() == updates * dt / history_s + 1).all()
