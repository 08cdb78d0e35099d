"""The ``hislo`` command line (typer + rich). Thin: parsing and printing only, no physics.

Each stage contributes its own sub-application from its package (``hislo.<stage>.cli``);
this module only mounts them. Every :class:`~hislo.errors.HisloError` is printed as a
one-paragraph message and exits with status 2, never as a traceback.
"""

from __future__ import annotations

import sys

import typer
from rich.console import Console

from hislo.errors import HisloError

app = typer.Typer(
    name="hislo",
    help="High-impact shovel loading: impact force on the truck body, truck and seat "
         "vibration, operator exposure to ISO 2631-1/-5 and EU 2002/44/EC.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
console = Console(stderr=True)


def _mount() -> None:
    """Mount the sub-applications of every stage (imported lazily inside their commands)."""
    from hislo.impact.cli import impact_app
    from hislo.reporting.cli import reproduce_app
    from hislo.scenario.cli import scenario_app

    app.add_typer(scenario_app, name="scenario")
    app.add_typer(impact_app, name="impact")
    app.add_typer(reproduce_app, name="reproduce")
    from hislo.scenario.equipment_cli import equipment_app
    app.add_typer(equipment_app, name="equipment")
    # stage sub-applications (one line each; keep alphabetical):
    from hislo.dumping.cli import dem_app; app.add_typer(dem_app, name="dem")  # noqa: E702
    from hislo.study.cli import optimise_cmd, run_cmd, sweep_cmd
    app.command("run")(run_cmd), app.command("sweep")(sweep_cmd)
    app.command("optimise")(optimise_cmd)
    from hislo.vibration.cli import vibration_app; app.add_typer(vibration_app, name="vibration")  # noqa: E702
    from hislo.iso2631.cli import wbv_app
    app.add_typer(wbv_app, name="wbv")


_mount()


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``hislo`` console script."""
    try:
        app(args=argv, standalone_mode=False)
    except HisloError as exc:
        console.print(f"[bold red]error:[/] {exc}", highlight=False)
        sys.exit(2)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort:
        console.print("aborted")
        sys.exit(130)
    except Exception as exc:  # click usage errors
        import click

        if isinstance(exc, click.ClickException):
            exc.show()
            sys.exit(exc.exit_code)
        raise


if __name__ == "__main__":  # pragma: no cover
    main()
