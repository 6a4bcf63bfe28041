"""A third-party vehicle FMU written with pythonfmu (not with this project's export layer).

One sprung mass (body on a spring-damper over an unsprung wheel) crossing the bridge, following
the interface contract of docs/interface.md: outputs contact[1].x and contact[1].Fz, inputs
contact[1].z, contact[1].vz, contact[1].az (end-of-step values), parameters speed and x0.
Integrated with Newmark average acceleration; displacements from static equilibrium, downward.
"""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class SprungMass(Fmi2Slave):
    author = "vbi test suite"
    description = "third-party sprung-mass vehicle (pythonfmu)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.ms = 40000.0
        self.mw = 2000.0
        self.k = 1.2e6
        self.c = 2.0e4
        self.speed = 30.0
        self.x0 = 0.0
        self.z = 0.0
        self.vz = 0.0
        self.az = 0.0
        self.u = 0.0
        self.ud = 0.0
        self.udd = 0.0
        self.x = 0.0
        self.fz = (self.ms + self.mw) * 9.81
        self.t0 = None
        for name in ("speed", "x0"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("contact[1].x", causality=Fmi2Causality.output, getter=lambda: self.x))
        self.register_variable(Real("contact[1].Fz", causality=Fmi2Causality.output, getter=lambda: self.fz))
        for f in ("z", "vz", "az"):
            self.register_variable(Real(f"contact[1].{f}", causality=Fmi2Causality.input,
                                        getter=lambda f=f: getattr(self, f),
                                        setter=lambda v, f=f: setattr(self, f, v)))

    def exit_initialization_mode(self):
        self.udd = (self.k * self.z + self.c * self.vz) / self.ms
        self.x = self.x0
        self._force()

    def _force(self):
        q = (self.ms + self.mw) * 9.81
        self.fz = q - self.mw * self.az + self.k * (self.u - self.z) + self.c * (self.ud - self.vz)

    # complete state for rollback (pythonfmu saves only registered variables by default)
    _STATE = ("speed", "x0", "z", "vz", "az", "u", "ud", "udd", "x", "fz", "t0")

    def _get_fmu_state(self):
        return {k: getattr(self, k) for k in self._STATE}

    def _set_fmu_state(self, state):
        for k, v in state.items():
            setattr(self, k, v)

    def do_step(self, t, h):
        if self.t0 is None:
            self.t0 = t
        up = self.u + h * self.ud + 0.25 * h * h * self.udd
        vp = self.ud + 0.5 * h * self.udd
        a = (self.k * self.z + self.c * self.vz - self.c * vp - self.k * up) / (self.ms + 0.5 * h * self.c + 0.25 * h * h * self.k)
        self.u = up + 0.25 * h * h * a
        self.ud = vp + 0.5 * h * a
        self.udd = a
        self.x = self.x0 + self.speed * (t + h - self.t0)
        self._force()
        return True
