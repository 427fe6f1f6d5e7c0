"""``nmloop analyze torso`` prints the seed's linearization numbers (K 3.80-3.81, Tables 5.2-5.3)."""
from neuromuscular_bringup.cli import main
from neuromuscular_bringup.torso_analysis import torso_analysis_lines


def test_analyze_torso_reproduces_the_printed_numbers(capsys):
    assert main(["analyze", "torso"]) == 0
    text = capsys.readouterr().out
    assert text.strip() == "\n".join(torso_analysis_lines())
    for printed in ("18.2811i", "3.5760i", "5.7615i", "1.0265i",          # K 3.80-3.81 (slug ft²)
                    "3.6099", "-4.7299", "-27.5133", "-0.4867",            # Table 5.3a
                    "-306.54", "-46.37", "-9.62", "-2.12", "-21.0000",     # Table 5.2
                    "k_p = 0.0383, k_v = 0.0180"):
        assert printed in text, printed
