"""An independent, pure-Python quadrotor plant, packaged as an FMI 2.0 co-simulation FMU with
pythonfmu (built at test time by tests/python/test_foreign_plant.py).

It is written from docs/equations.md section 1 only, not from the Rust sources, and shares
nothing with them but the interface contract: the same variable names, causalities and SI units
as QuadrotorPlant.fmu, so that SmcBpController.fmu can fly it unchanged.

    outputs    x, y, z [m], phi, theta, psi [rad], x_dot, y_dot, z_dot [m/s],
               phi_dot, theta_dot, psi_dot [rad/s]         (start values = initial state)
    inputs     U1 (thrust) [N], U2, U3 [N], U4 [N]           (held over a communication step)
    parameters m, l, Ix, Iy, Iz, g, d, k, max_step           (paper Table 1 defaults)

    x''     = (U1/m)(sin psi sin phi + cos psi sin theta cos phi)
    y''     = (U1/m)(-cos psi sin phi + sin psi sin theta cos phi)
    z''     = (U1/m) cos theta cos phi - g
    phi''   = (Iy - Iz)/Ix theta' psi' + (l/Ix) U2
    theta'' = (Iz - Ix)/Iy phi' psi'   + (l/Iy) U3
    psi''   = (Ix - Iy)/Iz phi' theta' + (d/Iz) U4

One communication step h is ceil(h / max_step) equal classical RK4 sub-steps with the inputs held.
A non-finite state or |x|, |y|, |z| > 1e4 m fails the step (fmi2Error) and keeps the old state.

Deliberately plain Python floats and the math module (no numpy): a 12-element state is faster
that way, and the file has no dependency beyond pythonfmu itself.
"""
import math

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real

STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi",
               "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot", "psi_dot")
INPUT_NAMES = ("U1", "U2", "U3", "U4")
# name, default (paper Table 1), description
PARAMETERS = (
    ("m", 1.1, "mass [kg]"),
    ("l", 0.21, "arm length [m]; roll/pitch torque = l*U2, l*U3"),
    ("Ix", 1.22, "moment of inertia about body x [kg.m2]"),
    ("Iy", 1.22, "moment of inertia about body y [kg.m2]"),
    ("Iz", 2.2, "moment of inertia about body z [kg.m2]"),
    ("g", 9.8, "gravitational acceleration [m/s2]"),
    ("d", 1.0, "yaw-moment coefficient [m]; yaw torque = d*U4"),
    ("k", 2.0, "rotor thrust coefficient of the paper's mixer (unused: U1..U4 act directly)"),
    ("max_step", 1e-3, "largest RK4 sub-step [s]"),
)
POSITION_LIMIT = 1e4


def derivative(s, u1, u2, u3, u4, m, l, ix, iy, iz, g, d):
    """dX/dt for the state tuple s (STATE_NAMES order)."""
    _, _, _, phi, theta, psi, vx, vy, vz, p, q, r = s
    sphi, cphi = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(theta), math.cos(theta)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    a = u1 / m
    return (
        vx, vy, vz, p, q, r,
        a * (spsi * sphi + cpsi * sth * cphi),
        a * (-cpsi * sphi + spsi * sth * cphi),
        a * cth * cphi - g,
        (iy - iz) / ix * q * r + l / ix * u2,
        (iz - ix) / iy * p * r + l / iy * u3,
        (ix - iy) / iz * p * q + d / iz * u4,
    )


def rk4(s, dt, args):
    k1 = derivative(s, *args)
    k2 = derivative(tuple(a + 0.5 * dt * b for a, b in zip(s, k1)), *args)
    k3 = derivative(tuple(a + 0.5 * dt * b for a, b in zip(s, k2)), *args)
    k4 = derivative(tuple(a + dt * b for a, b in zip(s, k3)), *args)
    return tuple(a + dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
                 for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4))


def substep_count(h, max_step):
    """ceil(h / max_step), at least 1, tolerant of rounding (h = max_step gives 1, not 2)."""
    return max(1, math.ceil(h / max_step * (1.0 - 1e-12)))


class PyQuadrotorPlant(Fmi2Slave):
    author = "quadrotor-fmu tests"
    description = ("Independent pure-Python quadrotor plant (docs/equations.md section 1), "
                   "same interface as QuadrotorPlant.fmu")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name in STATE_NAMES:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.continuous,
                                        initial=Fmi2Initial.exact))
        for name in INPUT_NAMES:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input,
                                        variability=Fmi2Variability.continuous))
        for name, default, text in PARAMETERS:
            setattr(self, name, default)
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.fixed,
                                        initial=Fmi2Initial.exact, description=text))

    def do_step(self, current_time, step_size):
        n = substep_count(step_size, self.max_step)
        dt = step_size / n
        args = (self.U1, self.U2, self.U3, self.U4,
                self.m, self.l, self.Ix, self.Iy, self.Iz, self.g, self.d)
        s = tuple(getattr(self, name) for name in STATE_NAMES)
        for _ in range(n):
            s = rk4(s, dt, args)
        if not all(math.isfinite(v) for v in s) or max(abs(s[0]), abs(s[1]), abs(s[2])) > POSITION_LIMIT:
            self.log(f"step from t = {current_time} s failed: state {s}; the old state is kept")
            return False
        for name, value in zip(STATE_NAMES, s):
            setattr(self, name, value)
        return True
