"""Vehicle numbers, V* and the drag polar; wind field derivatives."""

import math

import numpy as np
import pytest

from harness.environment.atmosphere import isa_density
from harness.environment.wind import ConstantWind, SinusoidalWind
from harness.vehicle import Normalization


def test_isa_sea_level_and_11km():
    assert isa_density(0.0) == pytest.approx(1.225, rel=1e-4)
    assert isa_density(11000.0) == pytest.approx(0.3639, rel=1e-3)


def test_v_star_minimizes_polar_power(vehicle, rho, v_star):
    # V* of the paper, (K/(3 rho_bar^2 C_D0))^(1/4) in normalized units, is ~21.6 m/s at ISA sea level
    norm = Normalization.for_vehicle(vehicle, rho)
    v_bar = (vehicle.k_induced / (3 * norm.rho_bar**2 * vehicle.cd0)) ** 0.25
    assert v_bar * norm.v_n_mps == pytest.approx(v_star, rel=1e-12)
    assert v_star == pytest.approx(21.6, abs=0.05)
    v = np.linspace(0.8 * v_star, 1.2 * v_star, 4001)
    p = vehicle.level_power_w(v, rho)
    assert v[np.argmin(p)] == pytest.approx(v_star, abs=0.01)
    # the power at V*: drag polar with C_L = 2W/(rho V^2 S), D = q S (C_D0 + K C_L^2)
    w = vehicle.mass_kg * 9.80665
    q = 0.5 * rho * v_star**2
    cl = w / (q * vehicle.wing_area_m2)
    d = q * vehicle.wing_area_m2 * (vehicle.cd0 + vehicle.k_induced * cl**2)
    assert vehicle.level_power_w(v_star, rho) == pytest.approx(d * v_star, rel=1e-12)
    # at minimum power the induced drag is three times the parasite drag
    assert vehicle.k_induced * cl**2 == pytest.approx(3 * vehicle.cd0, rel=1e-9)
    # K from E_max: max L/D = 1/(2 sqrt(K C_D0))
    assert 1 / (2 * math.sqrt(vehicle.k_induced * vehicle.cd0)) == pytest.approx(vehicle.e_max)


def test_stall_speed_and_cl_at_v_star(vehicle, rho, v_star):
    assert vehicle.stall_speed_mps(rho) == pytest.approx(19.7, abs=0.05)
    cl = vehicle.mass_kg * 9.80665 / (0.5 * rho * v_star**2 * vehicle.wing_area_m2)
    assert cl == pytest.approx(1.25, abs=0.01)


@pytest.mark.parametrize("direction", [0.0, 37.0, 90.0, 225.0])
def test_sinusoidal_jacobian_matches_finite_differences(direction, rng):
    w = SinusoidalWind(mean_speed_mps=9.5, direction_deg=direction, amplitude_x=0.3, amplitude_y=0.2,
                       wavenumber_rad_per_m=2e-3)  # fmt: skip
    x, y, h = rng.uniform(-3000, 3000, (3, 50))
    j = w.jacobian(x, y, h, 0.0)
    e = 1e-3
    for k, (dx, dy, dh) in enumerate([(e, 0, 0), (0, e, 0), (0, 0, e)]):
        fd = (w.velocity(x + dx, y + dy, h + dh, 0.0) - w.velocity(x - dx, y - dy, h - dh, 0.0)) / (2 * e)
        np.testing.assert_allclose(j[..., :, k], fd, atol=1e-9)
    np.testing.assert_array_equal(w.time_derivative(x, y, h, 0.0), 0.0)


def test_wind_direction_is_toward():
    v = ConstantWind(5.0, 90.0).velocity(0.0, 0.0, 0.0, 0.0)
    np.testing.assert_array_equal(v, [5.0, 0.0, 0.0])  # air moves east, exactly
    v = SinusoidalWind(mean_speed_mps=9.5, direction_deg=90, wavenumber_rad_per_m=1e-3).velocity(0, 0, 0, 0)
    np.testing.assert_array_equal(v, [9.5, 0.0, 0.0])


def test_one_parameterization_for_every_backend():
    """Constant and sinusoidal winds are one family: the kernel and Systems/wind.xml read it."""
    from harness.environment.wind import stack_winds

    c = ConstantWind(8.0, 30.0).sinusoid()
    assert c is not None and c.uniform and (c.amplitude_x, c.amplitude_y, c.wavenumber_rad_per_m) == (0, 0, 0)
    s = SinusoidalWind(9.5, 60.0, 0.1, 0.2, 2e-3).sinusoid()
    assert s is not None and not s.uniform and (s.amplitude_x, s.amplitude_y) == (0.1, 0.2)
    batch = stack_winds([SinusoidalWind(amplitude_x=a, amplitude_y=a) for a in (0.1, 0.3)])
    x = np.array([100.0, 100.0])
    np.testing.assert_array_equal(
        batch.velocity(x, x, 0.0 * x, 0.0 * x)[:, 0],
        [
            SinusoidalWind(amplitude_x=a, amplitude_y=a).velocity(100.0, 100.0, 0.0, 0.0)[0]
            for a in (0.1, 0.3)
        ],
    )
    mixed = stack_winds([ConstantWind(5.0, 30.0), ConstantWind(8.0, 30.0)])
    np.testing.assert_allclose(
        mixed.velocity(x, x, 0 * x, 0 * x)[:, 1], [5.0 * np.cos(np.radians(30)), 8.0 * np.cos(np.radians(30))]
    )
    with pytest.raises(ValueError, match="mixes wind types"):
        stack_winds([ConstantWind(5.0), SinusoidalWind()])


def test_jsbsim_flies_both_members_of_the_family_in_xml():
    from harness.plants.jsbsim.plant import JSBSimPlant

    for w in (ConstantWind(5.0, 30.0), SinusoidalWind()):
        assert JSBSimPlant(1, w).wind_coupling == "xml"


# ------------------------------------------------------------------ batching winds (stack_winds)


def _each(winds, rng):
    """Velocity and Jacobian of flight i of a stacked field equal winds[i]'s, at random points."""
    from harness.environment.wind import stack_winds

    stacked = stack_winds(winds)
    n = len(winds)
    x, y = rng.uniform(-5000, 5000, (2, n))
    h, t = np.zeros(n), np.zeros(n)
    for i, w in enumerate(winds):
        np.testing.assert_allclose(stacked.velocity(x, y, h, t)[i], w.velocity(x[i], y[i], 0.0, 0.0), atol=1e-12)
        np.testing.assert_allclose(stacked.jacobian(x, y, h, t)[i], w.jacobian(x[i], y[i], 0.0, 0.0), atol=1e-15)
    return stacked


def test_stack_winds_flies_each_flight_its_own_field(rng):
    s = _each([ConstantWind(5.0, 30.0), ConstantWind(8.0, 30.0), ConstantWind(2.0, 30.0)], rng)
    assert isinstance(s, SinusoidalWind) and s.direction_deg == 30.0 and isinstance(s.direction_deg, float)
    _each([ConstantWind(5.0, 30.0), ConstantWind(5.0, 200.0)], rng)
    s = _each([SinusoidalWind(mean_speed_mps=7.0, direction_deg=200.0, wavenumber_rad_per_m=2e-3),
               SinusoidalWind(mean_speed_mps=9.5, direction_deg=200.0, amplitude_y=0.4, wavenumber_rad_per_m=2e-3)],
              rng)  # fmt: skip
    assert isinstance(s.amplitude_x, float) and s.amplitude_x == 0.25  # equal values stay scalars
    assert np.asarray(s.amplitude_y).tolist() == [0.25, 0.4]


def test_stack_winds_keeps_one_field_and_refuses_what_it_cannot_batch():
    from dataclasses import dataclass

    from harness.environment.wind import WindField, stack_winds
    from harness.environment.wind import uniform_or_array as _uniform

    @dataclass(frozen=True)
    class Gust(WindField):  # a field outside the sinusoidal family
        speed_mps: float

        def velocity(self, x_m, y_m, h_m, t_s):
            return np.zeros(np.shape(x_m) + (3,))

        jacobian = time_derivative = velocity

    w = SinusoidalWind()
    assert stack_winds([w]) is w and stack_winds([w, SinusoidalWind()]) is w
    with pytest.raises(ValueError, match="^stack_winds needs at least one field$"):
        stack_winds([])
    with pytest.raises(ValueError, match="^a batch mixes wind types$"):
        stack_winds([w, ConstantWind(1.0)])
    assert stack_winds([Gust(1.0), Gust(1.0)]) == Gust(1.0)
    with pytest.raises(ValueError, match="cannot batch Gust fields with different parameters"):
        stack_winds([Gust(1.0), Gust(2.0)])
    assert _uniform([5.0]) == 5.0 and type(_uniform([3, 3])) is float
    assert np.asarray(_uniform([3.0, 4.0])).tolist() == [3.0, 4.0] and np.asarray(_uniform([3, 4])).dtype == float


def test_sample_passes_every_coordinate():
    """WindField.sample evaluates at (x, y, h, t) as given (a field that depends on all four)."""
    from dataclasses import dataclass

    from harness.environment.wind import WindField

    @dataclass(frozen=True)
    class Probe(WindField):
        def velocity(self, x_m, y_m, h_m, t_s):
            return np.stack([np.asarray(x_m) + 0 * y_m, np.asarray(y_m) + 0 * x_m, np.asarray(h_m) + t_s], axis=-1)

        def jacobian(self, x_m, y_m, h_m, t_s):
            return np.zeros(np.shape(x_m) + (3, 3)) + np.asarray(x_m + y_m + h_m + t_s)[..., None, None]

        def time_derivative(self, x_m, y_m, h_m, t_s):
            return np.zeros(np.shape(x_m) + (3,)) + np.asarray(x_m + y_m + h_m + t_s)[..., None]

    s = Probe().sample(np.array([1.0]), np.array([2.0]), np.array([30.0]), np.array([400.0]))
    assert s.velocity.tolist() == [[1.0, 2.0, 430.0]]
    assert np.all(s.jacobian == 433.0) and np.all(s.time_derivative == 433.0)


def test_sincos_deg_exact_at_quadrants_and_ordinary_elsewhere():
    """(sin, cos) of degrees: exact 0/±1 at every multiple of 90° (scalar and array paths, no
    −0.0), the math library's values elsewhere."""
    from harness.environment.wind import sincos_deg

    quads = [-450.0, -360.0, -270.0, -180.0, -90.0, 0.0, 90.0, 180.0, 270.0, 360.0, 450.0, 540.0, 630.0]
    expected = [(-1.0, 0.0), (0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 1.0), (1.0, 0.0),
                (0.0, -1.0), (-1.0, 0.0), (0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)]  # fmt: skip
    for a, e in zip(quads, expected, strict=True):
        s, c = sincos_deg(a)
        assert (s, c) == e and type(s) is float and type(c) is float, a
        assert math.copysign(1.0, s) > 0 or s != 0.0, a  # no -0.0
        assert math.copysign(1.0, c) > 0 or c != 0.0, a
    s, c = sincos_deg(np.array(quads))
    assert list(zip(s.tolist(), c.tolist(), strict=True)) == expected
    assert not np.signbit(s[np.asarray(s) == 0.0]).any() and not np.signbit(c[np.asarray(c) == 0.0]).any()
    others = np.array([1.0, 30.0, 45.5, 91.0, 179.0, 200.0, -33.0, 359.0])
    s, c = sincos_deg(others)
    np.testing.assert_array_equal(s, np.sin(np.radians(others)))
    np.testing.assert_array_equal(c, np.cos(np.radians(others)))
    for a in others:
        assert sincos_deg(float(a)) == (math.sin(math.radians(a)), math.cos(math.radians(a)))
    s, c = sincos_deg(np.array([90, 180, 30]))  # integer input
    assert s.dtype == float and s.tolist()[:2] == [1.0, 0.0] and c.tolist()[:2] == [0.0, -1.0]


def test_sinusoidal_sample_is_its_velocity_jacobian_and_time_derivative():
    """SinusoidalWind.sample (the loop's one call per update, magnitude evaluated once) gives
    bitwise what velocity, jacobian and time_derivative give one by one, per-flight parameters
    included, and its Jacobian is the field's derivative (central differences)."""
    rng = np.random.default_rng(3)
    n = 7
    w = SinusoidalWind(mean_speed_mps=rng.uniform(5, 12, n), direction_deg=rng.uniform(0, 360, n),
                       amplitude_x=rng.uniform(0, 0.5, n), amplitude_y=0.2,
                       wavenumber_rad_per_m=rng.uniform(1e-3, 1e-2, n))  # fmt: skip
    x, y, h, t = rng.uniform(-2e3, 2e3, n), rng.uniform(-2e3, 2e3, n), np.full(n, 100.0), 0.0
    s = w.sample(x, y, h, t)
    for got, want in ((s.velocity, w.velocity(x, y, h, t)), (s.jacobian, w.jacobian(x, y, h, t)),
                      (s.time_derivative, w.time_derivative(x, y, h, t))):  # fmt: skip
        assert got.shape == want.shape and np.array_equal(got.view(np.int64), want.view(np.int64))
    d = 1e-3
    num = np.stack([(w.velocity(x + d * (j == 0), y + d * (j == 1), h, t) - w.velocity(x - d * (j == 0), y - d * (j == 1), h, t))
                    / (2 * d) for j in range(2)], axis=-1)  # fmt: skip
    np.testing.assert_allclose(s.jacobian[..., :, :2], num, rtol=1e-6, atol=1e-12)
    assert np.all(s.jacobian[..., 2, :] == 0.0) and np.all(s.jacobian[..., :, 2] == 0.0)
