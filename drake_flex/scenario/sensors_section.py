"""The scenario section ``sensors``: what the law reads."""

import dataclasses
import math

from drake_flex.base.checks import check_choice, check_positive

SENSOR_KINDS = ("exact", "measured")
ESTIMATORS = ("observer", "ekf")
OBSERVER_DAMPINGS = ("floor", "model")
# laws that read neither y nor the joints through the observer
OWN_SENSING = ("lqr", "lqg")
DISTURBANCE_NOISE = 1.0e-4  # (N m)^2 / s


@dataclasses.dataclass
class SensorsConfig:
    """``kind`` exact: the law reads the arm's exact y and ydot (and
    state), as a model does. ``measured``: it reads their estimate by an
    observer on its own model (drake_flex.systems.sensors) from encoders
    of ``encoder_counts`` counts per revolution (0: unquantised) and a
    root strain gauge per flexible link with white noise of standard
    deviation ``strain_std`` (strain), sampled with the law at its
    control.sample_period (a digital law: the observer's estimate at a
    sample uses that sample's measurement), the noise drawn from
    ``seed``. ``process_noise`` [(N m)^2 s per joint] is
    the torque noise the observer's Kalman gain assumes: larger follows
    unmodelled torques faster, smaller filters the sensors' noise more.
    ``disturbance_noise`` [(N m)^2 / s per joint] is the random walk of
    the torque the observer estimates beside the state (a disturbance,
    friction its model lacks), so that a constant one leaves no bias in
    the estimate (0: none estimated). ``estimator`` observer: that
    observer, its gain the steady state's of the arm linearised at the
    target; ekf: an extended Kalman filter on the law's model
    (drake_flex.compiled.ekf: its gain from the covariance it carries
    along the run, the model's Jacobian at each estimate; the same
    process_noise, no disturbance estimated). ``observer_damping`` floor:
    the observer predicts with the law's model, every bending mode damped
    at design.damping_floor (drake_flex.systems.sensors.observer_model:
    an observer that assumes more damping than the beam has mispredicts
    its modes, and the loop may fail where the rule judged it stable);
    model: with the law's model's own damping (exact estimates when the
    model is the arm's, no margin for a less damped beam)."""

    kind: str = "exact"
    encoder_counts: int = 4096
    strain_std: float = 1.0e-6
    process_noise: float = 1.0e-6
    disturbance_noise: float = DISTURBANCE_NOISE
    seed: int = 0
    estimator: str = "observer"
    observer_damping: str = "floor"

    def validate(self, law: str, sample_period: float | None) -> None:
        """ValueError naming the first invalid field."""
        check_choice("sensors.kind", self.kind, SENSOR_KINDS)
        check_choice("sensors.estimator", self.estimator, ESTIMATORS)
        check_choice("sensors.observer_damping", self.observer_damping,
                     OBSERVER_DAMPINGS)
        counts = self.encoder_counts
        if isinstance(counts, bool) or not isinstance(counts, int) \
                or not 0 <= counts <= 2**40:
            raise ValueError("sensors.encoder_counts must be a whole number "
                             f"of counts per revolution in 0..2^40 (0: "
                             f"unquantised), got {counts!r:.40}")
        if isinstance(self.strain_std, bool) or not isinstance(
                self.strain_std, (int, float)) or not (
                math.isfinite(self.strain_std) and 0 <= self.strain_std < 1):
            raise ValueError("sensors.strain_std must be a strain in "
                             f"[0, 1), got {self.strain_std!r:.40}")
        check_positive("sensors.process_noise", self.process_noise)
        if not 1e-12 <= self.process_noise <= 1e12:
            raise ValueError("sensors.process_noise must be in [1e-12, "
                             f"1e12] (N m)^2 s, got {self.process_noise!r}")
        noise = self.disturbance_noise
        if isinstance(noise, bool) or not isinstance(noise, (int, float)) \
                or not (noise == 0 or 1e-12 <= noise <= 1e12):
            raise ValueError("sensors.disturbance_noise must be 0 or in "
                             f"[1e-12, 1e12] (N m)^2 / s, got {noise!r:.40}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) \
                or not 0 <= self.seed < 2**32:
            raise ValueError(f"sensors.seed must be in [0, 2^32), got "
                             f"{self.seed!r:.40}")
        if self.kind == "measured" and law in OWN_SENSING and (
                law == "lqg" or self.estimator != "ekf"):
            raise ValueError(
                f"sensors.kind measured is for the laws reading y or the "
                f"joints, and for {law} with sensors.estimator ekf (the "
                "whole state estimated); lqg has its own sensors: "
                "lqg.encoder_std, lqg.strain_std")
        if self.kind == "measured" and sample_period is None:
            raise ValueError(
                "sensors.kind measured needs a digital law: set "
                "control.sample_period (or --sample-rate), the period "
                "the sensors are read at")

    def observer_spec(self, target):
        """What a design rule at a period judges the law reading through
        (design_observed.ObserverSpec): the observer of these sensors,
        its gain at the joint angles ``target``; None when the law reads
        exact signals or an EKF (whose loop the rules do not judge)."""
        if self.kind != "measured" or self.estimator != "observer":
            return None
        from drake_flex.systems.controllers.design_observed import (
            ObserverSpec,
        )

        return ObserverSpec(self.encoder_counts, float(self.strain_std),
                            float(self.process_noise),
                            float(self.disturbance_noise),
                            tuple(float(v) for v in target),
                            self.observer_damping == "floor")
