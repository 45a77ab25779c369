"""What run *i* of a campaign is: its law, its block, its model mismatch and sensor noise.

Pure and reproducible: run *i* of the campaign with seed *S* draws its disturbance from
``numpy.random.SeedSequence(S, spawn_key=(i // 2,))`` (the generator
``SeedSequence(S).spawn(...)`` hands out, so that no run depends on how many the campaign
has), and runs it with the event-based law when *i* is even, the time-based law when it
is odd: runs 2k and 2k + 1 are the same disturbance under both laws (a paired
comparison). Any run can be drawn, and so run, alone (``eventplan run --campaign-seed S
--campaign-index I``).
"""

from __future__ import annotations

import math
import shlex
from dataclasses import dataclass
from typing import Any

import numpy as np

from eventplan.cli_support import InputError
from eventplan.experiment.blocks import BLOCK_LINKS, Block
from eventplan.experiment.runner import ControllerKind, RunConfig

__all__ = ["CampaignRanges", "RunSpec", "draw_run", "draw_runs"]

#: The laws of a pair of runs, by ``index % 2``.
LAWS = (ControllerKind.EVENT, ControllerKind.TIME)
#: The longest block a campaign draws [s] (issue 11: durations up to 60 s).
MAX_CAMPAIGN_BLOCK_S = 60.0
#: The largest seed a run's world takes (``eventplan run --seed``).
MAX_SEED = 2**32 - 1


@dataclass(frozen=True)
class CampaignRanges:
    """The ranges the disturbances are drawn from (uniformly), and what every run shares.

    Attributes
    ----------
    workpieces : int
        Workpieces per run.
    max_time_s : float, s
        Simulated time limit of every run.
    block_start_s : tuple of float, s
        When the stick reaches the link, from the start of the run.
    block_duration_s : tuple of float, s
        How long it presses (issue 11: up to 60 s).
    payload_mass_error, payload_inertia_error : float
        The controller's payload mass (inertia) is ``1 + e`` times the true one, ``e`` in
        ``[-x, x]``.
    joint_noise_rad : float, rad
        Upper end of the joint-angle noise's standard deviation (from 0).
    camera_noise_m : tuple of float, m
        The vision estimate's standard deviation per axis.
    """

    workpieces: int = 1
    max_time_s: float = 120.0
    block_start_s: tuple[float, float] = (1.0, 20.0)
    block_duration_s: tuple[float, float] = (0.5, 60.0)
    payload_mass_error: float = 0.2
    payload_inertia_error: float = 0.3
    joint_noise_rad: float = 1e-4
    camera_noise_m: tuple[float, float] = (0.0, 0.003)

    def __post_init__(self) -> None:
        if self.workpieces < 1:
            raise InputError(f"campaign workpieces {self.workpieces} should be >= 1")
        if not (math.isfinite(self.max_time_s) and self.max_time_s >= 1.0):
            raise InputError(f"campaign max_time_s {self.max_time_s} should be >= 1 s")
        for name in ("block_start_s", "block_duration_s", "camera_noise_m"):
            low, high = getattr(self, name)
            if not (math.isfinite(low) and math.isfinite(high) and 0 <= low <= high):
                raise InputError(f"campaign {name} ({low}, {high}) should be 0 <= low <= high")
        if self.block_start_s[0] < 0.5:
            raise InputError(f"campaign block_start_s starts at {self.block_start_s[0]} s; "
                             "a block starts at 0.5 s or later")
        if self.block_duration_s[1] > MAX_CAMPAIGN_BLOCK_S:
            raise InputError(f"campaign block_duration_s up to {self.block_duration_s[1]} s; "
                             f"at most {MAX_CAMPAIGN_BLOCK_S:g} s")
        for name in ("payload_mass_error", "payload_inertia_error", "joint_noise_rad"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 <= value < 1):
                raise InputError(f"campaign {name} {value} should be in [0, 1)")

    def to_dict(self) -> dict[str, Any]:
        """The ranges as JSON-ready data.

        Returns
        -------
        dict
            One key per attribute (pairs as two-element lists).
        """
        return {"workpieces": self.workpieces, "max_time_s": self.max_time_s,
                "block_start_s": list(self.block_start_s),
                "block_duration_s": list(self.block_duration_s),
                "payload_mass_error": self.payload_mass_error,
                "payload_inertia_error": self.payload_inertia_error,
                "joint_noise_rad": self.joint_noise_rad,
                "camera_noise_m": list(self.camera_noise_m)}


@dataclass(frozen=True)
class RunSpec:
    """One run of a campaign: where it comes from and what it runs.

    Attributes
    ----------
    campaign_seed : int
    index : int
        Its place in the campaign (0-based), its key on the cluster.
    config : RunConfig
        What :func:`~eventplan.experiment.runner.run_task` runs.
    """

    campaign_seed: int
    index: int
    config: RunConfig

    @property
    def law(self) -> ControllerKind:
        """The run's law."""
        return self.config.controller

    def command(self, ranges: CampaignRanges, task: str = "carry") -> str | None:
        """The shell command that runs this run alone.

        Parameters
        ----------
        ranges : CampaignRanges
            The campaign's (the draw depends on them: the options that differ from the
            defaults are repeated).
        task : str
            The task file or built-in name.

        Returns
        -------
        str or None
            ``eventplan run --campaign-seed S --campaign-index I ...``; None when the
            ranges are not what ``eventplan campaign``'s options can set (a library
            caller's: :func:`draw_run` reproduces the run).
        """
        if ranges != cli_ranges(ranges.workpieces, ranges.max_time_s,
                                ranges.block_duration_s[1]):
            return None
        words = ["eventplan", "run", "--campaign-seed", str(self.campaign_seed),
                 "--campaign-index", str(self.index)]
        if task != "carry":
            words += ["--task", task]
        defaults = CampaignRanges()
        if ranges.workpieces != defaults.workpieces:
            words += ["--workpieces", str(ranges.workpieces)]
        if ranges.max_time_s != defaults.max_time_s:
            words += ["--max-time", f"{ranges.max_time_s!r}"]
        if ranges.block_duration_s[1] != defaults.block_duration_s[1]:
            words += ["--max-block", f"{ranges.block_duration_s[1]!r}"]
        return shlex.join(words)

    def to_dict(self) -> dict[str, Any]:
        """The run's parameters as JSON-ready data.

        Returns
        -------
        dict
            ``campaign_seed``, ``index``, ``law``, ``seed`` (the world's), ``block``,
            ``payload_mass_error``, ``payload_inertia_error``, ``joint_noise_rad``,
            ``camera_noise_m``, ``workpieces``, ``max_time_s``.
        """
        c = self.config
        return {"campaign_seed": self.campaign_seed, "index": self.index,
                "law": str(c.controller), "seed": c.seed,
                "block": c.blocks[0].to_dict() if c.blocks else None,
                "payload_mass_error": c.payload_mass_error,
                "payload_inertia_error": c.payload_inertia_error,
                "joint_noise_rad": c.joint_noise_rad, "camera_noise_m": c.camera_noise_m,
                "workpieces": c.workpieces, "max_time_s": c.max_time_s}


def cli_ranges(workpieces: int, max_time_s: float, max_block_s: float) -> CampaignRanges:
    """The ranges the command-line options set (the rest stay at their defaults).

    Parameters
    ----------
    workpieces : int
    max_time_s : float, s
    max_block_s : float, s
        Upper end of the block duration.

    Returns
    -------
    CampaignRanges
    """
    low = CampaignRanges().block_duration_s[0]
    return CampaignRanges(workpieces=workpieces, max_time_s=max_time_s,
                          block_duration_s=(min(low, max_block_s), max_block_s))


def draw_run(campaign_seed: int, index: int, ranges: CampaignRanges | None = None) -> RunSpec:
    """Run ``index`` of the campaign with seed ``campaign_seed``.

    Parameters
    ----------
    campaign_seed : int
        >= 0.
    index : int
        >= 0.
    ranges : CampaignRanges, optional
        Default: :class:`CampaignRanges`'s.

    Returns
    -------
    RunSpec

    Raises
    ------
    InputError
        A negative seed or index.
    """
    if campaign_seed < 0 or index < 0:
        raise InputError(f"campaign seed {campaign_seed} and index {index} should be >= 0")
    ranges = ranges or CampaignRanges()
    rng = np.random.default_rng(np.random.SeedSequence(campaign_seed, spawn_key=(index // 2,)))
    links = sorted(BLOCK_LINKS)
    block = Block(arm=int(rng.integers(1, 3)), link=links[int(rng.integers(len(links)))],
                  start_s=float(rng.uniform(*ranges.block_start_s)),
                  duration_s=float(rng.uniform(*ranges.block_duration_s)))
    config = RunConfig(
        controller=LAWS[index % 2], workpieces=ranges.workpieces,
        seed=int(rng.integers(0, MAX_SEED + 1)), blocks=(block,),
        max_time_s=ranges.max_time_s,
        payload_mass_error=float(rng.uniform(-1, 1) * ranges.payload_mass_error),
        payload_inertia_error=float(rng.uniform(-1, 1) * ranges.payload_inertia_error),
        joint_noise_rad=float(rng.uniform(0, ranges.joint_noise_rad)),
        camera_noise_m=float(rng.uniform(*ranges.camera_noise_m)))
    return RunSpec(campaign_seed, index, config)


def draw_runs(campaign_seed: int, runs: int, ranges: CampaignRanges | None = None
              ) -> list[RunSpec]:
    """Runs 0 .. ``runs - 1`` of a campaign.

    Parameters
    ----------
    campaign_seed : int
    runs : int
        >= 1.
    ranges : CampaignRanges, optional

    Returns
    -------
    list of RunSpec

    Raises
    ------
    InputError
        ``runs`` < 1.
    """
    if runs < 1:
        raise InputError(f"--runs {runs}: a campaign has at least one run")
    return [draw_run(campaign_seed, i, ranges) for i in range(runs)]
