"""What a design rule at a sample period found (design_sampled,
ct_sampled): the margins it requires, and the record a run's
metrics.json keeps of the design (``sampled_design``)."""

from __future__ import annotations

import dataclasses

from drake_flex.systems.controllers.design_margins import Margins

# what a sampled design must hold at every actuator input
GAIN_MARGIN_DB, PHASE_MARGIN_DEG = 6.0, 30.0


@dataclasses.dataclass
class SampledDesign:
    """What the rule found at one period: the mu chosen, the margins of
    the sampled loop on the refined beam at the damping floor, and
    whether they meet the required ones (``report`` says why not)."""

    period: float
    delay_periods: int
    damping_floor: float
    margins: Margins | None
    realised: bool
    report: str | None = None
    lag: float | None = None  # tau_f [s] of the mu kept (fast_lag)
    settled_deviation: float | None = None  # tau_f |y_m'(t_s)| per rad
    fastest_Td: float | None = None  # followed within 1e-3 at that lag
    actuator_lag: list | None = None  # the torque lags L / R judged [s]
    observer: bool = False  # the loop judged reads the sensors' observer

    def summary(self) -> dict:
        """The figures a run's metrics.json keeps."""
        m = self.margins
        return {"period": self.period, "delay_periods": self.delay_periods,
                "damping_floor": self.damping_floor,
                "realised": self.realised, "lag": self.lag,
                "actuator_lag": self.actuator_lag,
                "observer": self.observer,
                "settled_deviation": self.settled_deviation,
                "fastest_Td": self.fastest_Td,
                "gain_margin_db": None if m is None else m.gain_db.tolist(),
                "phase_margin_deg": (None if m is None
                                     else m.phase_deg.tolist())}


__all__ = ["GAIN_MARGIN_DB", "PHASE_MARGIN_DEG", "SampledDesign"]
