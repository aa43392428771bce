"""Two flexible links (a planar chain), De Luca and Siciliano's arm."""

from drake_flex.kinds import PlantKind, register_plant
from drake_flex.models.params import TwoFlexibleParams
from drake_flex.systems import plants


def make_plant(params, n_modes: int):
    """The arm's plant system (defined on first use)."""
    return plants.TwoFlexibleLinkPlant(params, n_modes)


KIND = register_plant(PlantKind(
    name="flexflex", params=TwoFlexibleParams, num_joints=2,
    make_plant=make_plant, flexible=True, flexible_links=2,
    payload_beam="beam2",
    description="two flexible links, assumed modes per link (De Luca "
    "and Siciliano's arm)",
    defaults={
        # two modes per link: the whole arm's first two frequencies within
        # 1e-5 of the converged model's (1.420 and 2.647 Hz)
        "n_modes": 2, "reference.target": [0.5, 0.5],
        "reference.amplitude": [0.5, 0.5], "reference.frequency": 0.5,
        "initial_condition.q": [0.0, 0.0], "initial_condition.v": [0.0, 0.0],
        "disturbance.torque": [0.0, 0.0], "saturation.limit": [50.0, 50.0],
        # the joints' rigid inertias at rest are 0.62 and 0.13 kg m^2 and
        # the first bending mode is near 8.9 rad/s: PD near 2 rad/s, and
        # computed torque's error dynamics near 2.5 and 7.5 rad/s behind
        # the prefilter
        "pd.kp": [2.0, 1.0], "pd.kd": [2.0, 1.0],
        "ct.kp": [25.0, 25.0], "ct.kd": [10.0, 10.0],
        "dynamic.K1": [40.0, 40.0],
        # LQR: the generic weights (100, 1e4, 1) bend a link to 21% of its
        # length on the 0.5 rad steps; these keep it near 8% and settle
        # in about 6 s with torques near 1 N m
        **{f"{law}.{key}": value for law in ("lqr", "lqg") for key, value
           in (("q_joint", [30.0, 30.0]), ("q_deflection", 3.0e4),
               ("r", [10.0, 10.0]))},
    },
))
