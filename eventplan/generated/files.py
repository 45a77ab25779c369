"""The folder ``eventplan codegen`` writes and ``eventplan verify-code`` reads (issue 10 §3).

One folder holds, printed from one task model:

- ``supervisor``: the net's tables and step (:mod:`codegen.c_printer`, :mod:`codegen.py_printer`);
- ``promela``: the same net for SPIN (:mod:`codegen.promela_printer`);
- ``controller``: the continuous controller of both arms (:mod:`codegen.controller_c`,
  :mod:`codegen.controller_py`);
- ``planner``: the closed-form profile planner (:mod:`codegen.profile_planner`);

and ``manifest.json``: the generator's version, the task (its name and where it was read
from), and per unit its files and the SHA-256 of the description it was printed from. The
checks read the files as they are on disk (an edited file is what gets checked); the
manifest says which model they claim to come from, and :func:`read_generated` refuses a
folder whose manifest is missing, malformed or names a file that is not there.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from eventplan.cli_support import InputError

__all__ = ["MANIFEST", "ROLES", "GeneratedFolder", "GeneratedUnit", "read_generated",
           "write_generated"]

MANIFEST = "manifest.json"
#: The units, in the order they are written and checked.
ROLES = ("supervisor", "promela", "controller", "planner")
_LANGUAGES = {"c", "python", "promela"}


@dataclass(frozen=True)
class GeneratedUnit:
    """One printed unit of a generated folder.

    Attributes
    ----------
    role : str
        One of :data:`ROLES`.
    language : str
        ``c``, ``python`` or ``promela``.
    files : tuple of str
        File names inside the folder (C: the header first, then the source).
    digest : str
        SHA-256 of the description it was printed from.
    prefix : str
        The C symbols' prefix (C units), or the module's stem.
    """

    role: str
    language: str
    files: tuple[str, ...]
    digest: str
    prefix: str

    def to_dict(self) -> dict[str, Any]:
        """The manifest's entry.

        Returns
        -------
        dict
            JSON-ready values.
        """
        return {"role": self.role, "language": self.language, "files": list(self.files),
                "digest": self.digest, "prefix": self.prefix}


@dataclass(frozen=True)
class GeneratedFolder:
    """A generated folder, as its manifest describes it.

    Attributes
    ----------
    folder : Path
    generator : str
        The generator's version.
    task_name : str
    task_source : str
        The built-in task's name or the task file's path, as given to ``eventplan codegen``.
    net : str
        The net's name.
    units : tuple of GeneratedUnit
    """

    folder: Path
    generator: str
    task_name: str
    task_source: str
    net: str
    units: tuple[GeneratedUnit, ...]

    def unit(self, role: str, language: str) -> GeneratedUnit | None:
        """The unit of a role in a language, if the folder has it.

        Parameters
        ----------
        role, language : str

        Returns
        -------
        GeneratedUnit or None
        """
        return next((u for u in self.units if (u.role, u.language) == (role, language)), None)

    def text(self, name: str) -> str:
        """A file's text.

        Parameters
        ----------
        name : str
            A file name of one of the units.

        Returns
        -------
        str
        """
        return (self.folder / name).read_text()

    def to_dict(self) -> dict[str, Any]:
        """The manifest (``manifest.json``, and ``eventplan codegen --json``).

        Returns
        -------
        dict
            JSON-ready values.
        """
        return {"generator": self.generator, "task": self.task_name,
                "task_source": self.task_source, "net": self.net,
                "units": [u.to_dict() for u in self.units]}


def write_generated(task_file: str, out_dir: Path, target: str = "all") -> GeneratedFolder:
    """Print every unit of a task's controller into a folder, with the manifest.

    Parameters
    ----------
    task_file : str
        A task file (TOML) or a built-in task's name.
    out_dir : Path
        The folder (created if missing; files of the same names are replaced).
    target : str
        ``c``, ``python`` or ``all`` (the Promela model is written with the C).

    Returns
    -------
    GeneratedFolder
        What was written.

    Raises
    ------
    InputError
        A bad task file, or a net the generator refuses (unbounded, counts past 255).
    """
    from codegen.c_printer import print_c
    from codegen.controller_c import print_controller_c
    from codegen.controller_py import print_controller_python
    from codegen.errors import CodegenError
    from codegen.profile_planner import planner_model
    from codegen.profile_planner import print_c as print_planner_c
    from codegen.profile_planner import print_python as print_planner_python
    from codegen.promela_printer import place_invariants, print_promela
    from codegen.py_printer import print_python
    from codegen.supervisor import GENERATOR_VERSION
    from eventplan.controller.generated import describe
    from eventplan.task import load_task
    from petrikit.analysis.invariants import invariant_analysis

    if target not in ("c", "python", "all"):
        raise InputError(f"target {target!r} should be c, python or all")
    task = load_task(task_file, check_reach=False, certify_gains=False)
    supervisor = supervisor_of(task.net, str(task.source))
    controller = describe(*arm_models(task), target_region=task.workpiece.region)
    try:
        planner = planner_model()
    except CodegenError as err:
        raise InputError(f"the profile planner cannot be printed: {err}") from None
    out_dir.mkdir(parents=True, exist_ok=True)
    units: list[GeneratedUnit] = []

    def write(role: str, language: str, files: dict[str, str], digest: str,
              prefix: str) -> None:
        for name, text in files.items():
            (out_dir / name).write_text(text)
        units.append(GeneratedUnit(role, language, tuple(files), digest, prefix))

    c_wanted, py_wanted = target in ("c", "all"), target in ("python", "all")
    if c_wanted:
        c = print_c(supervisor)
        write("supervisor", "c", {c.header_name: c.header, f"{c.prefix}.c": c.source},
              supervisor.digest(), c.prefix)
        invariants = place_invariants(supervisor, invariant_analysis(task.net))
        pml = print_promela(supervisor, invariants)
        write("promela", "promela", {pml.file_name: pml.text}, pml.digest,
              pml.file_name.removesuffix(".pml"))
        cc = print_controller_c(controller)
        write("controller", "c", {cc.header_name: cc.header, f"{cc.prefix}.c": cc.source},
              controller.digest(), cc.prefix)
        pc = print_planner_c(planner)
        write("planner", "c", {pc.header_name: pc.header, f"{pc.prefix}.c": pc.source},
              pc.digest, pc.prefix)
    if py_wanted:
        stem = f"ep_{supervisor.name.replace('-', '_')}_supervisor"
        write("supervisor", "python", {f"{stem}.py": print_python(supervisor)},
              supervisor.digest(), stem)
        stem = f"ep_{controller.name}_controller"
        write("controller", "python", {f"{stem}.py": print_controller_python(controller)},
              controller.digest(), stem)
        write("planner", "python", {"ep_profile_planner.py": print_planner_python(planner)},
              planner.digest(), "ep_profile_planner")
    folder = GeneratedFolder(folder=out_dir, generator=GENERATOR_VERSION, task_name=task.name,
                             task_source=task_file, net=supervisor.name, units=tuple(units))
    (out_dir / MANIFEST).write_text(json.dumps(folder.to_dict(), indent=2) + "\n")
    return folder


def supervisor_of(net: Any, where: str) -> Any:
    """The net's supervisor description, sized by its reachability graph.

    Parameters
    ----------
    net : PetriNet
    where : str
        Where the net came from (named in an error).

    Returns
    -------
    SupervisorModel

    Raises
    ------
    InputError
        The graph is not complete within 10^6 states, or the generator refuses the net
        (:func:`codegen.supervisor.supervisor_model_of`, with ``where`` in the message).
    """
    from codegen.errors import CodegenError
    from codegen.supervisor import supervisor_model_of

    try:
        return supervisor_model_of(net)
    except CodegenError as err:
        raise InputError(f"{where}: {err}") from None


def arm_models(task: Any) -> tuple[list[Any], list[str]]:
    """The controller's models of the task's arms (no payload) and their names.

    Parameters
    ----------
    task : TaskModel

    Returns
    -------
    models : list of Puma560
    names : list of str
    """
    from eventplan.experiment.world_setup import world_config
    from verification.sim.scenarios import controller_model

    config = world_config(task)
    return ([controller_model(config, i) for i in range(len(task.arms))],
            [arm.name for arm in task.arms])


def read_generated(folder: Path) -> GeneratedFolder:
    """Read a generated folder's manifest and check that its files are there.

    Parameters
    ----------
    folder : Path

    Returns
    -------
    GeneratedFolder

    Raises
    ------
    InputError
        No such folder, no manifest, malformed JSON, a missing or mistyped field (named with
        its path), an unknown role or language, or a listed file that is missing.
    """
    path = folder / MANIFEST
    if not folder.is_dir():
        raise InputError(f"{folder}: no such folder (write one with `eventplan codegen --out`)")
    if not path.is_file():
        raise InputError(f"{path}: missing; {folder} was not written by `eventplan codegen`")
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise InputError(f"{path}: not JSON ({err})") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: the manifest should be a JSON object")

    def field(obj: dict[str, Any], key: str, kind: type, where: str) -> Any:
        if key not in obj:
            raise InputError(f"{path}: {where}{key} is missing")
        if not isinstance(obj[key], kind):
            raise InputError(f"{path}: {where}{key} should be a {kind.__name__}, "
                             f"got {obj[key]!r}")
        return obj[key]

    units = []
    for k, entry in enumerate(field(data, "units", list, "")):
        where = f"units[{k}]."
        if not isinstance(entry, dict):
            raise InputError(f"{path}: units[{k}] should be an object")
        role = field(entry, "role", str, where)
        language = field(entry, "language", str, where)
        if role not in ROLES:
            raise InputError(f"{path}: {where}role {role!r} should be one of {', '.join(ROLES)}")
        if language not in _LANGUAGES:
            raise InputError(f"{path}: {where}language {language!r} should be one of "
                             f"{', '.join(sorted(_LANGUAGES))}")
        files = field(entry, "files", list, where)
        if not files or not all(isinstance(f, str) and f and "/" not in f for f in files):
            raise InputError(f"{path}: {where}files should be a non-empty list of file names")
        for name in files:
            if not (folder / name).is_file():
                raise InputError(f"{folder / name}: listed in {path} ({where}files) but missing")
        units.append(GeneratedUnit(role, language, tuple(files),
                                   field(entry, "digest", str, where),
                                   field(entry, "prefix", str, where)))
    return GeneratedFolder(folder=folder, generator=field(data, "generator", str, ""),
                           task_name=field(data, "task", str, ""),
                           task_source=field(data, "task_source", str, ""),
                           net=field(data, "net", str, ""), units=tuple(units))
