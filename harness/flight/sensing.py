"""Sensors and wind estimation in the guidance loop (``guidance.sensing: estimated``).

The paper assumes perfect in-situ measurement of the wind and of its gradients. Here the
guidance law gets what a small UAV can estimate instead, from the same sensor models on both
plants (they see only :class:`harness.plants.contract.PlantState` and the true wind field):

* airspeed (pitot-static): V_m = lag(V) + b_V + n_V, n_V ~ N(0, σ_V²) white at the sensor rate,
  first-order lag of time constant τ (tubing and filtering), exact discretization;
* heading and flight-path angle (attitude/heading reference): ψ_m = ψ + b_ψ + n_ψ,
  γ_m = γ + n_γ; the heading is the air-relative course the plants report;
* the autopilot flies on the same sensors: it holds the measured airspeed and heading at the
  commands, so the plants (which track true values) are sent the commands less the biases;
* GPS position and ground velocity: fixes at ``gps.rate_hz``, each the truth of ``latency_s``
  earlier plus white noise (σ_r per axis, σ_v per axis); the true ground velocity is
  V (sin ψ cos γ, cos ψ cos γ, sin γ) + W(x, y, h), the point-mass model's kinematics.

Wind estimate at each GPS fix: Ŵ = v_GPS - V_m (sin ψ_m cos γ_m, cos ψ_m cos γ_m, sin γ_m),
averaged over the fixes of the last ``wind_window_s`` (a moving average). Gradient estimate: at
each update, the least-squares fit Ŵ_i = a_i + J_i,x (x - x_now) + J_i,y (y - y_now) over the
fixes of the last ``gradient_window_s`` (a moving-window least squares), with a ridge
λ = (σ̂² + σ_m²)/σ_J² that pulls the unobservable directions (a straight path sees only the
along-track derivative) to zero, σ̂² the predicted per-fix variance of Ŵ, σ_m the
``model_error_mps`` (what a plane cannot fit: even ideal sensors need the ridge) and σ_J the
``gradient_prior_per_s``. The fit gives the slope near the middle of the window, i.e. about half
a window behind the aircraft.
∂W/∂h and ∂W/∂t are not estimated (0 to the law).

Noise is seeded per flight by (``seed``, initial heading), so the strategies of one heading
and the two models meet the same noise sequence (common random numbers).

Units SI (m, s, m/s, rad inside; deg in the configuration); frames x east, y north, h up.
With ideal sensors (all noise, biases, lag and latency zero) in still air the estimates are
exactly the true values (ground - air velocity is exactly 0), so the loop flies exactly the
paper's perfect-measurement path.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from harness.environment.wind import WindField, WindSample
from harness.plants.contract import Array, PlantState


@dataclass(frozen=True)
class SensorModels:
    """Noise (1σ, white), bias, lag and rate of every sensor; SI except the angles (deg)."""

    sample_rate_hz: float = 5.0
    airspeed_noise_mps: float = 0.0
    airspeed_bias_mps: float = 0.0
    airspeed_lag_s: float = 0.0
    heading_noise_deg: float = 0.0
    heading_bias_deg: float = 0.0
    flight_path_noise_deg: float = 0.0
    gps_rate_hz: float = 5.0
    gps_position_noise_m: float = 0.0
    gps_velocity_noise_mps: float = 0.0
    gps_latency_s: float = 0.0
    seed: int = 0

    def wind_noise_variance(self, airspeed_mps: float) -> Array:
        """Predicted variance (3,) of one fix's Ŵ for level flight (γ = 0) at ``airspeed_mps``,
        averaged over heading (east and north alike): σ_v² + σ_V²/2 + V² σ_ψ²/2, and
        σ_v² + V² σ_γ² for the vertical component (white noise only; biases, lag and latency
        add no variance in steady flight)."""
        sv, sV = self.gps_velocity_noise_mps, self.airspeed_noise_mps
        spsi, sgam = math.radians(self.heading_noise_deg), math.radians(self.flight_path_noise_deg)
        h = sv**2 + 0.5 * sV**2 + 0.5 * (airspeed_mps * spsi) ** 2
        return np.array([h, h, sv**2 + (airspeed_mps * sgam) ** 2])


@dataclass(frozen=True)
class EstimatorSettings:
    """Windows of the wind and gradient estimators, s; prior σ of a gradient, 1/s; σ of what a
    plane W = a + J r does not capture over the window (curvature, lag), m/s."""

    wind_window_s: float = 2.0
    gradient_window_s: float = 60.0
    gradient_prior_per_s: float = 0.01
    model_error_mps: float = 0.1


def air_velocity(v: Array, psi: Array, gam: Array) -> Array:
    """Air-relative velocity (n, 3), m/s: V (sin ψ cos γ, cos ψ cos γ, sin γ)."""
    cg = np.cos(gam)
    return np.stack([v * np.sin(psi) * cg, v * np.cos(psi) * cg, v * np.sin(gam)], axis=-1)


@dataclass
class Measurement:
    """What the guidance law is given at an update (arrays over flights)."""

    airspeed_mps: Array
    heading_rad: Array
    wind: WindSample


@dataclass
class Sensing:
    """Sensors and estimators of a batch of ``n`` flights; call :meth:`observe` at every sensor
    tick (1/``sample_rate_hz``) and :meth:`measure` at every guidance update."""

    models: SensorModels
    estimator: EstimatorSettings
    initial_heading_deg: Array
    _rng: list[np.random.Generator] = field(init=False, repr=False)
    _tick: int = field(init=False, default=0)
    _truth: deque[tuple[Array, Array]] = field(init=False, repr=False)
    _fixes: deque[tuple[float, Array, Array]] = field(init=False, repr=False)
    _v_lag: Array | None = field(init=False, default=None)
    _last_air: tuple[Array, Array] | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        m = self.models
        period = 1.0 / m.sample_rate_hz
        self._gps_every = max(1, round(m.sample_rate_hz / m.gps_rate_hz))
        self._latency_ticks = round(m.gps_latency_s / period)
        self._rng = [
            np.random.default_rng([int(m.seed), int(round(float(h) * 1000.0)) % (2**32)])
            for h in np.asarray(self.initial_heading_deg, float)
        ]
        self._truth = deque(maxlen=self._latency_ticks + 1)
        keep = max(self.estimator.wind_window_s, self.estimator.gradient_window_s) * m.gps_rate_hz
        self._fixes = deque(maxlen=max(1, int(math.ceil(keep - 1e-9))) + 1)
        self._alpha = 1.0 - math.exp(-period / m.airspeed_lag_s) if m.airspeed_lag_s > 0 else 1.0

    @property
    def period_s(self) -> float:
        return 1.0 / self.models.sample_rate_hz

    def _noise(self, sigma: float, k: int = 1) -> Array:
        """(n,) or (n, k) white noise of σ ``sigma`` (exactly 0 when σ = 0, no draw)."""
        n = len(self._rng)
        if sigma == 0.0:
            return np.zeros(n) if k == 1 else np.zeros((n, k))
        draws = np.array([r.standard_normal(k) for r in self._rng])
        return sigma * (draws[:, 0] if k == 1 else draws)

    def observe(self, s: PlantState, wind: WindField) -> None:
        """One sensor tick at the plant state ``s`` in the true ``wind``."""
        m = self.models
        v, psi, gam = s.airspeed_mps, s.heading_rad, s.flight_path_rad
        air = air_velocity(v, psi, gam)
        ground = air + wind.velocity(s.x_east_m, s.y_north_m, s.altitude_m, s.t_s)
        pos = np.stack([s.x_east_m, s.y_north_m, s.altitude_m], axis=-1)
        self._truth.append((pos, ground))
        # air data every tick
        if self._v_lag is None or self._alpha == 1.0:
            self._v_lag = np.asarray(v, float).copy()
        else:
            self._v_lag = self._v_lag + self._alpha * (v - self._v_lag)
        v_m = self._v_lag + m.airspeed_bias_mps + self._noise(m.airspeed_noise_mps)
        psi_m = psi + math.radians(m.heading_bias_deg) + self._noise(math.radians(m.heading_noise_deg))
        gam_m = gam + self._noise(math.radians(m.flight_path_noise_deg))
        self._last_air = (v_m, psi_m)
        if self._tick % self._gps_every == 0:
            p_true, g_true = self._truth[0]
            p_gps = p_true + self._noise(m.gps_position_noise_m, 3)
            v_gps = g_true + self._noise(m.gps_velocity_noise_mps, 3)
            w_hat = v_gps - air_velocity(v_m, psi_m, gam_m)
            self._fixes.append((float(s.t_s.flat[0]) if np.ndim(s.t_s) else float(s.t_s), p_gps, w_hat))
        self._tick += 1

    def measure(self) -> Measurement:
        """Measured airspeed and heading and the estimated wind sample, from the ticks observed so
        far (the last one is the current state)."""
        if self._last_air is None:
            raise RuntimeError("Sensing.measure before any observe")
        n = len(self._rng)
        t_now = self._fixes[-1][0]
        est = self.estimator
        k_w = max(1, int(round(est.wind_window_s * self.models.gps_rate_hz)))
        recent = list(self._fixes)[-k_w:]
        w_est = np.mean([f[2] for f in recent], axis=0) if len(recent) > 1 else recent[0][2].copy()
        sel = [f for f in self._fixes if f[0] > t_now - est.gradient_window_s - 1e-9]
        jac = np.zeros((n, 3, 3))
        if len(sel) >= 3:
            p = np.stack([f[1] for f in sel], axis=1)  # (n, m, 3)
            w = np.stack([f[2] for f in sel], axis=1)  # (n, m, 3)
            a = np.concatenate([np.ones(p.shape[:2] + (1,)), p[..., :2] - p[:, -1:, :2]], axis=-1)  # (n, m, 3)
            v_mean = float(np.mean(self._last_air[0]))
            var = float(np.mean(self.models.wind_noise_variance(v_mean)[:2])) + est.model_error_mps**2
            ata = np.einsum("nmi,nmj->nij", a, a)
            # the prior's ridge, and at least a relative 1e-9 so that a straight path is solvable
            lam = np.maximum(var / est.gradient_prior_per_s**2, 1e-9 * (ata[:, 1, 1] + ata[:, 2, 2]) + 1e-12)
            ata[:, 1, 1] += lam
            ata[:, 2, 2] += lam
            atb = np.einsum("nmi,nmk->nik", a, w)
            theta = np.linalg.solve(ata, atb)  # (n, 3 regressors, 3 components)
            jac[:, :, 0] = theta[:, 1, :]
            jac[:, :, 1] = theta[:, 2, :]
        v_m, psi_m = self._last_air
        return Measurement(v_m, psi_m, WindSample(w_est, jac, np.zeros((n, 3))))


def autopilot_commands(models: SensorModels, airspeed_cmd_mps: Array, heading_cmd_rad: Array) -> tuple[Array, Array]:
    """The commands in the plant's true quantities: the autopilot regulates the *measured*
    airspeed and heading, so in steady state the true values are the commands less the sensor
    biases (its loops filter the white noise out; the plants track true values)."""
    return (
        airspeed_cmd_mps - models.airspeed_bias_mps,
        heading_cmd_rad - math.radians(models.heading_bias_deg),
    )


def estimation_errors(meas: Measurement, s: PlantState, truth: WindSample) -> dict[str, Array]:
    """Per-flight errors (estimate - truth) logged at every update, named with their units."""
    dj = meas.wind.jacobian - truth.jacobian
    dw = meas.wind.velocity - truth.velocity
    dpsi = np.mod(meas.heading_rad - s.heading_rad + math.pi, 2 * math.pi) - math.pi
    return {
        "airspeed_error_mps": meas.airspeed_mps - s.airspeed_mps,
        "heading_error_deg": np.degrees(dpsi),
        "wind_error_east_mps": dw[:, 0],
        "wind_error_north_mps": dw[:, 1],
        "wind_error_up_mps": dw[:, 2],
        "grad_error_xx_per_s": dj[:, 0, 0],
        "grad_error_xy_per_s": dj[:, 0, 1],
        "grad_error_yx_per_s": dj[:, 1, 0],
        "grad_error_yy_per_s": dj[:, 1, 1],
    }


#: Columns :func:`estimation_errors` adds to the per-update log with ``guidance.sensing: estimated``.
ESTIMATION_COLUMNS: tuple[str, ...] = (
    "airspeed_error_mps",
    "heading_error_deg",
    "wind_error_east_mps",
    "wind_error_north_mps",
    "wind_error_up_mps",
    "grad_error_xx_per_s",
    "grad_error_xy_per_s",
    "grad_error_yx_per_s",
    "grad_error_yy_per_s",
)
