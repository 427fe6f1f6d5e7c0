"""arm-stretch-reflex as data: its loop, and the errors that name a bad delay or muscle."""
import pytest

from neuromuscular_bringup.scenarios import ScenarioError, load_scenario
from neuromuscular_common.parameters import ParameterError

NAME = "arm-stretch-reflex"


def test_the_loop_is_the_biceps_heads_with_a_20_ms_delay_and_case_2_turns_it_off():
    s = load_scenario(NAME)
    spindle = s.parameters["spindle_reflex"]
    assert spindle["stretch_reflex_muscles"] == ["bicep_lh", "bicep_sh"]
    assert spindle["ia_conduction_delay"] + spindle["stretch_reflex_central_delay"] == pytest.approx(0.02)
    assert load_scenario(NAME, "2").parameters["spindle_reflex"]["stretch_reflex_gain"] == 0.0


@pytest.mark.parametrize("override, message", [
    ("spindle_reflex.ii_conduction_delay=0.3", "spindle_reflex.ii_conduction_delay = 0.3 s is not shorter"),
    ("spindle_reflex.stretch_reflex_central_delay=0.5", "stretch_reflex_central_delay = 0.5 s is not shorter"),
    ("spindle_reflex.ib_conduction_delay=0.0045", "ib_conduction_delay = 0.0045 s is not a whole number"),
    ("spindle_reflex.stretch_reflex_muscles=[biceps]", r"stretch_reflex_muscles.*unknown name\(s\) \['biceps'\]"),
    ("spindle_reflex.ia_conduction_delay=0.0", "needs 'ia_conduction_delay' >= one exchange step"),
])
def test_a_bad_delay_or_muscle_is_refused_naming_it(override, message):
    with pytest.raises((ScenarioError, ParameterError), match=message):
        load_scenario(NAME, None, [override])
