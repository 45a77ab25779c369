"""``eventplan``: the umbrella command line. Each subcommand is a module of ``eventplan.commands``.

Subcommands are imported lazily so that ``eventplan --help`` stays fast, imports nothing
heavy (PyBullet, CasADi) and so prints nothing but the help: its one-line summaries are
written here, beside the command they name.
"""

from __future__ import annotations

import importlib
from typing import NamedTuple

import click


class Subcommand(NamedTuple):
    """Where a subcommand lives and the summary ``eventplan --help`` shows for it.

    Attributes
    ----------
    target : str
        ``"module:attribute"`` of a click command.
    summary : str
        One line, shown whole by ``eventplan --help``.
    """

    target: str
    summary: str


SUBCOMMANDS: dict[str, Subcommand] = {
    "campaign": Subcommand("eventplan.commands.campaign:campaign_command",
                           "Run many closed-loop runs (random blocks, model mismatch, noise, "
                           "both laws) on dask and aggregate them."),
    "codegen": Subcommand("eventplan.commands.codegen:codegen_command",
                          "Print the task's supervisor, controller and planner as C99 and/or "
                          "Python."),
    "demo": Subcommand("eventplan.commands.demo:demo_command",
                       "The main job: verify the carry nets, run the carry task with both laws, "
                       "write the report."),
    "profile": Subcommand("eventplan.commands.profile:profile_command",
                          "Plan the minimum-time s-domain profile of SPEC eq. 4 (any case A-D)."),
    "run": Subcommand("eventplan.commands.run:run_command",
                      "Run a scenario of the carry task in closed loop (SPEC §4) and print "
                      "its metrics."),
    "sim": Subcommand("eventplan.commands.sim:sim_command",
                      "Run the PyBullet plant (two PUMA 560s at 1 kHz) and report contact "
                      "force, joint errors and the real-time factor."),
    "verify-code": Subcommand("eventplan.commands.verify_code:verify_code_command",
                              "Check generated code: compile, Eva, WP, SPIN, bisimulation, "
                              "back to back, mutants."),
    "stability": Subcommand("eventplan.commands.stability:stability_command",
                            "Stability of eq. 5 (continuous and sampled) and eq. 6-7 (along "
                            "the path) for one gain set."),
}


class LazyGroup(click.Group):
    """A click group whose subcommands are imported on first use."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        """The subcommands' names, sorted.

        Parameters
        ----------
        ctx : click.Context

        Returns
        -------
        list of str
        """
        return sorted(SUBCOMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        """Import and return the named subcommand (None for an unknown name).

        Parameters
        ----------
        ctx : click.Context
        cmd_name : str

        Returns
        -------
        click.Command or None
        """
        entry = SUBCOMMANDS.get(cmd_name)
        if entry is None:
            return None
        module_name, attribute = entry.target.split(":")
        command: click.Command = getattr(importlib.import_module(module_name), attribute)
        command.short_help = entry.summary
        return command

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """Write the commands' summaries from :data:`SUBCOMMANDS`, importing none of them.

        Parameters
        ----------
        ctx : click.Context
        formatter : click.HelpFormatter
        """
        rows = [(name, SUBCOMMANDS[name].summary) for name in self.list_commands(ctx)]
        with formatter.section("Commands"):
            # a summary is one line: never cut it to the terminal's width
            name_width = max(len(name) for name, _ in rows)
            formatter.width = max(formatter.width or 80, formatter.current_indent + name_width
                                  + 2 + max(len(summary) for _, summary in rows) + 2)
            formatter.write_dl(rows)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="eventplan")
def main() -> None:
    """Analysis and code generation for event-based robot control (SPEC.md)."""


if __name__ == "__main__":
    main()
