"""The design rules' sampled loop with the law reading the sensors through
the observer (drake_flex.systems.sensors.OutputObserver) instead of the
exact state: what a lab arm's loop is, linearised at rest.

At sample k the observer reads the sensors m[k] = C_f x[k] on the arm
(the refined beam: its encoders and root strain gauges) and the torque
e[k] the law held over the last period, and gives the law its current
estimate on the law's model (the module doc of sensors, linearised):

    prior = Phi_l x_hat + Gamma B_l (e[k] + d_hat)
    [x_hat, d_hat][k+1] = post = [prior, d_hat] + M (C_f x[k] - C_l prior)

The law reads post's x_hat (its [q, v] on its own model) where it read
the arm's: a digital law x_c[k+1] = Mkk x_c + Mkp x_law, its torque
c[k] = Ck x_c + Dk x_law (Dk: computed torque's static gain K; 0 for
the dynamic law, whose torque is its state's), held over the period
(``delay_periods`` 1: the one computed a period before). The observer
reads the held torque, so e[k+1] is the torque applied over [k, k+1).

The loop's state is [x, x_c, x_hat, d_hat, e, (the delayed torque),
the lagged joints' torques]; it is open at the actuator inputs like
design_sampled.SampledLoop (the observer reads the law's torque, not
the one the arm receives)."""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.models.sensing import measurement_std, sensor_matrix
from drake_flex.systems.controllers.actuator_lag import behind_actuators, place
from drake_flex.systems.controllers.design_loop import (
    at_rest,
    is_flexible,
    linear_plant,
    with_damping,
)
from drake_flex.systems.controllers.design_sampled import (
    SampledLoop,
    controller_map,
    zoh,
)


@dataclasses.dataclass(frozen=True)
class ObserverSpec:
    """The sensors and the observer a law reads through, as the scenario's
    ``sensors`` section gives them (OutputObserver's arguments): encoder
    counts, the gauges' noise, the observer's process and disturbance
    noise, the joint angles its gain is linearised at, and whether its
    model's modes are damped at the design's floor (sensors.observer_model)
    or keep the law's model's damping."""

    counts: int
    strain_std: float
    process_noise: float
    disturbance_noise: float
    q: tuple
    at_floor: bool = True

    def observer_map(self, model, period: float, floor: float,
                     q_loop=None) -> ObserverMap:
        """The map of the observer on ``model`` as the runs build it
        (sensors.observer_model at ``floor`` when ``at_floor``), its
        prediction linearised at rest at ``q_loop`` (None: zero)."""
        from drake_flex.systems.sensors import observer_model

        if self.at_floor:
            model = observer_model(model, floor)
        return observer_map(model, self.q,
                            self.counts, self.strain_std, period,
                            self.process_noise, self.disturbance_noise,
                            q_loop)


@dataclasses.dataclass
class ObserverMap:
    """The observer's linear one-period map on the law's model at a
    period: post = Pz z + Pe e + K C_f x (the module doc), z = [x_hat,
    d_hat], whose first n_x entries are x_hat (the law's [q, v])."""

    Rz: np.ndarray  # prior = Rz z + Re e
    Re: np.ndarray
    K: np.ndarray  # the Kalman gain M
    C_l: np.ndarray  # the law model's sensors
    n_x: int  # 2 nq of the law's model
    n_d: int  # the disturbance states (0 or n)

    def parts(self, C_f: np.ndarray):
        """(Pz, Pe, Px) of post = Pz z + Pe e + Px x, x the arm's state
        read through its sensors C_f."""
        nz = self.n_x + self.n_d
        E = np.eye(nz)[:, :self.n_x]
        F = E - self.K @ self.C_l
        Pz = F @ self.Rz + np.diag(np.r_[np.zeros(self.n_x),
                                         np.ones(self.n_d)])
        return Pz, F @ self.Re, self.K @ C_f


def observer_map(model, q, counts: int, strain_std: float, period: float,
                 process_noise: float, disturbance_noise: float = 0.0,
                 q_loop=None) -> ObserverMap:
    """The linear map of the OutputObserver built with these arguments:
    its gain M and its Gamma from sensors.observer_gain at q, the model's
    dynamics f in its prediction x + Gamma f linearised at rest at
    ``q_loop`` (None: zero)."""
    from drake_flex.systems.sensors import observer_gain

    std = measurement_std(model, counts, strain_std)
    _, gamma, C, _, K = observer_gain(model, q, std, period, process_noise,
                                      disturbance_noise)
    A, B, _ = linear_plant(model, None if q_loop is None
                           else at_rest(model, q_loop))
    Phi, GB = np.eye(A.shape[0]) + gamma @ A, gamma @ B
    n_x, n = Phi.shape[0], model.n_u
    n_d = n if disturbance_noise > 0.0 else 0
    Rz = np.hstack([Phi, GB if n_d else np.zeros((n_x, 0))])
    return ObserverMap(Rz, GB, K, C, n_x, n_d)


def observed_loop(Mkk: np.ndarray, Mkp: np.ndarray, Ck: np.ndarray,
                  Dk: np.ndarray | None, fine, observer: ObserverMap,
                  period: float, delay_periods: int, plant=None,
                  lag: np.ndarray | None = None) -> SampledLoop:
    """The loop of the module doc: the law's map (Mkk, Mkp, Ck, Dk; Mkp
    and Dk on its model's [q, v]) reading ``observer`` on the arm
    ``fine`` (linearised at rest, or ``plant`` = (A, B, S)) held over
    ``period``, behind the actuators' ``lag``."""
    A, Bu, _ = plant if plant is not None else linear_plant(fine)
    nx, n = A.shape[0], Bu.shape[1]
    A, Bu, m = behind_actuators(A, Bu, lag)
    Phi, Gp = zoh(A, Bu, period)
    Pz, Pe, Px = observer.parts(sensor_matrix(fine))
    nc, nz = Mkk.shape[0], Pz.shape[0]
    Dk = np.zeros((n, observer.n_x)) if Dk is None else Dk
    Ck = Ck.reshape(n, nc)
    N = nx + nc + nz + n + (n if delay_periods else 0) + m
    c, z = slice(nx, nx + nc), slice(nx + nc, nx + nc + nz)
    e = slice(nx + nc + nz, nx + nc + nz + n)
    M, G, H = np.zeros((N, N)), np.zeros((N, n)), np.zeros((n, N))
    place(M, G, Phi, Gp, nx, m)
    post = np.zeros((nz, N))  # the estimate at the sample, from the state
    post[:, :nx], post[:, z], post[:, e] = Px, Pz, Pe
    read = post[:observer.n_x]  # the law's [q, v]
    M[c] = Mkp @ read
    M[c, c] += Mkk
    M[z] = post
    command = Dk @ read
    command[:, c] += Ck
    if delay_periods:
        w = slice(e.stop, e.stop + n)
        M[w] = command  # computed now, applied next period
        H[:, w] = np.eye(n)
    else:
        H[:] = command
    M[e] = H  # the torque held over this period, read at the next
    return SampledLoop(M, G, H, period, estimate_rows=z.start + np.arange(n))


# an observer's loop is judged on the beam at the damping floor and at
# these multiples of it (0.5-2% for the 0.5% floor): an observer whose
# model is damped otherwise than the beam mispredicts its modes, so more
# damping than the observer assumes can also cost the loop its margins
OBSERVED_DAMPINGS = (1.0, 2.0, 4.0)


def observed_arms(fine, floor: float) -> list:
    """The refined arm ``fine`` at every OBSERVED_DAMPINGS of ``floor``
    (the arm alone when it is rigid)."""
    if not is_flexible(fine):
        return [fine]
    return [with_damping(fine, k * floor) for k in OBSERVED_DAMPINGS]


def observed_loops(maps, arms: list, observer: ObserverMap, period: float,
                   delay_periods: int, lag, plants=None) -> SampledLoop:
    """observed_loop of the law's ``maps`` (Mkk, Mkp, Ck, Dk) on the first
    of ``arms`` (observed_arms), its ``others`` the same on the rest;
    ``plants``: their linearisations, when known."""
    first, *others = (
        observed_loop(*maps, arm, observer, period, delay_periods,
                      plant=plant, lag=lag)
        for arm, plant in zip(arms, plants or [None] * len(arms),
                              strict=True))
    first.others = tuple(others)
    return first


def trial_loops(model, observer: ObserverMap, lag, fine, floor: float):
    """The loop design_sampled.design_mu judges for each trial design:
    the dynamic law (controller_map on its ``model``) reading
    ``observer`` on the refined arm ``fine`` at every OBSERVED_DAMPINGS
    (observed_loops), behind the actuators' ``lag``."""
    S = linear_plant(model)[2]
    arms = observed_arms(fine, floor)
    plants = [linear_plant(arm) for arm in arms]

    def loop(trial, arm, period, delay_periods, plant, acceleration):
        maps = (*controller_map(trial, S, model.n_q, period, acceleration),
                None)
        return observed_loops(maps, arms, observer, period, delay_periods,
                              lag, plants)

    return loop


__all__ = ["OBSERVED_DAMPINGS", "ObserverMap", "ObserverSpec", "observed_loop",
           "observed_arms", "observed_loops", "observer_map", "trial_loops"]
