"""A sweep runs what its rows say: one axis per key (a key on the grid
and on a random axis at once, or a whole vector beside one of its
entries, is refused), and its distributions are finite, with a standard
deviation >= 0 and min <= max (each of these used to run, or to label
rows with values another axis had overridden)."""

from pydrake.common.schema import Gaussian, Uniform, UniformDiscrete
import pytest

from drake_flex.app.sweep_jobs import make_jobs
from drake_flex.scenario import Scenario


@pytest.fixture(scope="module")
def base():
    return Scenario.for_plant("flex2", "dynamic")


@pytest.mark.parametrize("grid, random, fixed", [
    ({"dynamic.K1": [100.0, 200.0]}, {"dynamic.K1": Gaussian(150, 10)}, {}),
    ({"pd.kp[0]": [1.0, 2.0]}, {}, {"pd.kp[0]": 3.0}),
    ({"pd.kp[0]": [1.0, 2.0], "pd.kp[*]": [5.0]}, {}, {}),
    ({"pd.kp": [1.0, 2.0]}, {"pd.kp[0]": Uniform(1.0, 2.0)}, {}),
])
def test_a_value_on_two_axes_is_refused(base, grid, random, fixed):
    with pytest.raises(ValueError, match=r"set the same value; give each "
                       r"entry on one axis only$"):
        make_jobs(base, grid, random, samples=2, fixed=fixed)


def test_entries_of_one_vector_on_two_axes_are_fine(base):
    jobs = make_jobs(base, {"pd.kp[0]": [1.0, 2.0]},
                     {"pd.kp[1]": Uniform(3.0, 4.0)}, samples=2)
    assert len(jobs) == 4


@pytest.mark.parametrize("dist, what", [
    (Gaussian(1.0, float("nan")), r"stddev must be finite"),
    (Gaussian(1.0, -0.1), r"!Gaussian needs stddev >= 0"),
    (Uniform(0.0, float("inf")), r"max must be finite"),
    (Uniform(2.0, 1.0), r"!Uniform needs min <= max"),
    (UniformDiscrete([1.0, float("nan")]), r"values\[1\] must be finite"),
])
def test_a_distribution_that_means_nothing_is_refused(base, dist, what):
    with pytest.raises(ValueError, match=what):
        make_jobs(base, {}, {"dynamic.K1": dist}, samples=3)
