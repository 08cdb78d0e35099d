"""``hislo vibration`` sub-commands."""

from typer.testing import CliRunner

from hislo.errors import InputError
from hislo.vibration.cli import vibration_app


def test_modes_and_beam_print_frequencies(tmp_path):
    runner = CliRunner()
    res = runner.invoke(vibration_app, ["modes", "--n", "5", "--payload", "90.7 t",
                                        "--plot", str(tmp_path / "modes.png")])
    assert res.exit_code == 0, res.output
    assert "chassis" in res.output and (tmp_path / "modes.png").stat().st_size > 1000
    res = runner.invoke(vibration_app, ["beam", "--modes", "3"])
    assert res.exit_code == 0 and "rigid heave" in res.output


def test_bad_payload_is_an_input_error():
    res = CliRunner().invoke(vibration_app, ["modes", "--payload", "lots"])
    assert isinstance(res.exception, InputError) and "--payload" in str(res.exception)
