"""afferents_from checks the /muscle/state table at its boundary, at once: a valid table takes
the unchecked path and gives the checked path's numbers; a bad input is named."""
import numpy as np
import pytest

from muscle_model.muscles import STATE_FIELDS
from neuromuscular_common.body import load_body
from neuromuscular_common.parameters import resolve
from neuromuscular_common.stamped_array import StampedArray
from spindle_reflex.afferents import afferent_rates
from spindle_reflex.sensors import SENSOR_PARAMETERS, SpinalSensors, afferents_from

ROW = {"force": 300.0, "activation": 0.2, "fibre_length": 0.31, "fibre_velocity": 0.01,
       "optimal_length": 0.3, "max_isometric_force": 8000.0, "drive": 0.2}


def _table(**changes):
    values = np.array([[ROW[f] for f in STATE_FIELDS]] * 2)
    for field, value in changes.items():
        values[1, STATE_FIELDS.index(field)] = value
    return StampedArray(0, ("flexor", "extensor"), STATE_FIELDS, values)


@pytest.fixture
def sensors():
    return SpinalSensors(load_body("forearm"), resolve(SENSOR_PARAMETERS, {"body": "forearm"}))


def test_valid_table_equals_the_checked_rates(sensors):
    t = _table(fibre_velocity=-0.02)
    col = {f: t.column(f) for f in STATE_FIELDS}
    expected = afferent_rates(col["fibre_velocity"], col["fibre_length"], col["optimal_length"],
                              col["activation"], col["force"], col["max_isometric_force"],
                              sensors.coefficients)
    got = afferents_from(sensors, t)
    for j, kind in enumerate(("ia", "ii", "ib")):
        assert got[:, j].tobytes() == np.asarray(expected[kind]).tobytes()


@pytest.mark.parametrize("field, value, message", [
    ("fibre_velocity", np.nan, "fibre_velocity contains NaN"),
    ("fibre_length", np.inf, "fibre_length contains NaN"),
    ("activation", np.nan, "activation contains NaN"),
    ("force", np.nan, "fibre_force contains NaN"),
    ("optimal_length", 0.0, "optimal_length must be > 0"),
    ("max_isometric_force", -1.0, "max_isometric_force must be > 0"),
])
def test_bad_input_is_named(sensors, field, value, message):
    with pytest.raises(ValueError, match=message):
        afferents_from(sensors, _table(**{field: value}))


def test_a_field_the_afferents_do_not_read_is_not_checked(sensors):
    assert np.isfinite(afferents_from(sensors, _table(drive=np.nan))).all()
