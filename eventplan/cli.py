"""``eventplan``: the umbrella command line. Each subcommand is a module of ``eventplan.commands``.

Subcommands are imported lazily so that ``eventplan --help`` stays fast and a heavy
dependency (PyBullet, CasADi) is loaded only by the command that needs it.
"""

from __future__ import annotations

import importlib

import click

# name -> "module:attribute" of a click command.
SUBCOMMANDS: dict[str, str] = {
    "demo": "eventplan.commands.demo:demo_command",
    "nets": "petrikit.cli:verify_carry_command",
    "profile": "eventplan.commands.profile:profile_command",
    "sim": "eventplan.commands.sim:sim_command",
    "stability": "eventplan.commands.stability:stability_command",
}


class LazyGroup(click.Group):
    """A click group whose subcommands are imported on first use."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(SUBCOMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        target = SUBCOMMANDS.get(cmd_name)
        if target is None:
            return None
        module_name, attribute = target.split(":")
        return getattr(importlib.import_module(module_name), attribute)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="eventplan")
def main() -> None:
    """Analysis and code generation for event-based robot control (SPEC.md)."""


if __name__ == "__main__":
    main()
