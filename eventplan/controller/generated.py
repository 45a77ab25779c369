"""The generated controller behind the reference pipeline's call shape (issue 10 §1, §3).

:class:`GeneratedController` builds the description of :mod:`codegen.controller_model` from
the application's arms (the :class:`~verification.robot.Puma560` models the runner uses,
without payload), prints it with :mod:`codegen.controller_c` or :mod:`codegen.controller_py`,
builds or imports it, and answers one call per arm and cycle with ``(tau, saturated)``, as
``arm_state -> event_reference | reference | hold -> task_acceleration -> arm_torque`` of
:mod:`eventplan.controller.law` does:

- :meth:`~GeneratedController.event_torque`: eq. 6–7 on an :class:`ArmPath` (s measured
  from the arm, the profile and the bias);
- :meth:`~GeneratedController.reference_torque`: a :class:`Reference` given by the caller
  (the common reference of :mod:`eventplan.controller.sync`, or
  :func:`~eventplan.controller.law.time_reference` for the time-based baseline);
- :meth:`~GeneratedController.time_torque`: eq. 5, the path's profile planned in time, read
  t seconds into the step (what ``time_reference`` gives);
- :meth:`~GeneratedController.hold_torque`: a pose held at rest.

:meth:`~GeneratedController.set_payload` gives an arm's held workpiece (link 6's lumped data,
run-time). ``last_flags`` holds each arm's flags of the last call
(:data:`codegen.controller_program.SAFE_STOP_MASK`: a safe stop). Each call takes, for a
step planned from a located vision target, that target (``target_m``): the generated step
checks it against the region printed from the task (``FLAG_TARGET_RANGE``, a brake).

:class:`GeneratedPipeline` is the drop-in for the runner: the nine calls of the reference
pipeline with their signatures (``arm_state``, ``event_reference``, ``time_reference``,
``task_acceleration``, ``hold_acceleration``, ``arm_torque``, and a synchronised step's
``estimate_progress``, ``advance`` and ``follow``), where ``task_acceleration`` and
``hold_acceleration`` return a :class:`Command` and ``arm_torque`` runs the generated step
on it.
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from codegen.build import build_unit
from codegen.controller_c import ControllerCSources, print_controller_c
from codegen.controller_model import (
    DEFAULT_QD_MAX_RAD_S,
    ControllerModel,
    GroupData,
    ProfileTable,
    StepData,
    TargetRegion,
    arm_constants,
    controller_model,
    group_data,
    link_six_data,
    step_data,
)
from codegen.controller_program import MODE_EVENT, MODE_HOLD, MODE_REFERENCE, MODE_TIME
from codegen.controller_py import print_controller_python
from eventplan.controller import law as _law
from eventplan.controller.law import LocatedTarget, Reference
from eventplan.controller.paths import ArmPath
from eventplan.controller.sync import (
    FOLLOW_ENGAGE_M,
    FOLLOW_RELEASE_M,
    PROGRESS_GAIN,
    SYNC_LEAD_M,
    Follow,
    GroupReference,
    ProgressEstimate,
)
from eventplan.task.model import Bias, Gains
from trajgen.profile import Profile
from verification.robot import Puma560

__all__ = ["TARGETS", "Command", "GeneratedController", "GeneratedPipeline", "GroupState",
           "arm_step_data", "describe", "sync_group_data"]

TARGETS = ("c", "python")
_NO_BIAS = Bias(k0=0.0, k1=0.0, k2=0.0)
_ZEROS3 = np.zeros(3)  # a field of three the call leaves unset (no target, no follow offset)
_ZEROS3.flags.writeable = False


def describe(models: Sequence[Puma560], names: Sequence[str], name: str = "carry",
             qd_max_rad_s: float = DEFAULT_QD_MAX_RAD_S, *,
             target_region: TargetRegion | None = None) -> ControllerModel:
    """The controller description of the application's arms.

    Parameters
    ----------
    models : sequence of Puma560
        The controller's models of the arms, without payload, in arm order.
    names : sequence of str
        The arms' names.
    name : str
        The description's name (the C prefix is ``ep_<name>``).
    qd_max_rad_s : float
        Declared bound on the measured joint rates [rad/s].
    target_region : TargetRegion, optional
        Where a located vision target may be (the task's ``workpiece.region``); default
        none: every target given to the step stops it.

    Returns
    -------
    ControllerModel
    """
    return controller_model(name, tuple(arm_constants(m, n, qd_max_rad_s)
                                        for m, n in zip(models, names, strict=True)),
                            target_region)


def arm_step_data(path: ArmPath, gains: Gains, bias: Bias,
                  time_profile: Profile | None = None) -> StepData:
    """One step's data from the application's path, gains and bias.

    Parameters
    ----------
    path : ArmPath
        The step's path (segment, turn, profile).
    gains : Gains
        k_p, k_v, k_p_rot, k_v_rot.
    bias : Bias
        k0, k1, k2 of eq. 7.
    time_profile : Profile, optional
        The path's length planned with a finite duration (the runner's time profile), for
        the time-based reference of eq. 5.

    Returns
    -------
    StepData
        With the path's ``speed_limit_m_s`` (0.0 for None: no bound).

    Raises
    ------
    CodegenError
        A value that is not finite, or a negative speed limit.
    """
    limit = path.speed_limit_m_s
    return step_data(
        p0_m=path.p0_m, r0=path.r0, s_f=path.s_f, profile=path.profile,
        direction=None if path.segment is None else path.segment.direction_cosines,
        axis=None if path.turn is None else path.turn.axis,
        turn_rad_per_m=path.angle_per_length,
        gains=(gains.k_p, gains.k_v, gains.k_p_rot, gains.k_v_rot),
        bias=(bias.k0, bias.k1, bias.k2), time_profile=time_profile,
        speed_limit_m_s=0.0 if limit is None else float(limit))


def sync_group_data(group: GroupReference, gains: Gains, bias: Bias, dt_s: float) -> GroupData:
    """A synchronised step's common-reference data from the application's group.

    Parameters
    ----------
    group : GroupReference
        The group (its action set and common profile).
    gains : Gains
        The event's gains (k_v of the field).
    bias : Bias
        The event's bias (eq. 7 on the common scale).
    dt_s : float
        The control period [s].

    Returns
    -------
    GroupData
        With the lead :data:`eventplan.controller.sync.SYNC_LEAD_M`.
    """
    return group_data(group.action, group.profile, k_v=gains.k_v,
                      bias=(bias.k0, bias.k1, bias.k2), lead_m=SYNC_LEAD_M, dt_s=dt_s)


def _fill_profile(target: Any, table: ProfileTable) -> None:
    target.s0 = table.s0_m
    target.length = table.length_m
    for k in range(len(table.starts_m)):
        target.arc_start[k] = float(table.starts_m[k])
        target.arc_length[k] = float(table.lengths_m[k])
        target.arc_w[k] = float(table.w_m2_s2[k])
        target.arc_a[k] = float(table.a_m_s2[k])
        target.arc_u[k] = float(table.u_1_s2[k])


def _fill_group(target: Any, data: GroupData, n_max: int) -> None:
    if len(data.ratios) > n_max:
        raise ValueError(f"a group of {len(data.ratios)} arms: the generated advance takes at "
                         f"most N_ARMS = {n_max}")
    target.n = len(data.ratios)
    for i, k in enumerate(data.ratios):
        target.ratio[i] = k
    target.v_max, target.lead, target.dt = data.v_max, data.lead_m, data.dt_s
    _fill_profile(target.common, data.profile)
    target.common.k_v = data.k_v
    target.common.k0, target.common.k1, target.common.k2 = data.k0, data.k1, data.k2


def _fill_step(target: Any, data: StepData) -> None:
    target.has_segment = int(data.has_segment)
    target.has_turn = int(data.has_turn)
    for name in ("s_f", "turn_rad_per_m", "k_p", "k_v", "k_p_rot", "k_v_rot", "k0", "k1",
                 "k2"):
        setattr(target, name, float(getattr(data, name)))
    target.speed_limit = float(data.speed_limit_m_s)
    _fill_profile(target, data.profile)
    for i in range(3):
        target.p0[i] = float(data.p0_m[i])
        target.direction[i] = float(data.direction[i])
        target.axis[i] = float(data.axis[i])
        for k in range(3):
            target.r0[i][k] = float(data.r0[i, k])
    table = data.profile
    for k in range(len(table.starts_m)):
        target.arc_start[k] = float(table.starts_m[k])
        target.arc_length[k] = float(table.lengths_m[k])
        target.arc_w[k] = float(table.w_m2_s2[k])
        target.arc_a[k] = float(table.a_m_s2[k])
        target.arc_u[k] = float(table.u_1_s2[k])
    timed, clock = data.time_profile, data.time_table
    target.has_time = int(timed is not None)
    if timed is None or clock is None:
        return
    target.time_s0, target.time_length = timed.s0_m, timed.length_m
    for k in range(len(timed.starts_m)):
        target.time_arc_start[k] = float(timed.starts_m[k])
        target.time_arc_length[k] = float(timed.lengths_m[k])
        target.time_arc_w[k] = float(timed.w_m2_s2[k])
        target.time_arc_a[k] = float(timed.a_m_s2[k])
        target.time_arc_u[k] = float(timed.u_1_s2[k])
    for name in ("r", "h", "half", "w0", "w1", "w2", "w_peak", "a_p", "u_max"):
        setattr(target, f"t_{name}", getattr(clock, name))
    for i in range(4):
        target.t_hs[i] = clock.hs[i]
    target.t_mid, target.t_duration = clock.t_mid, clock.duration_s


def _fill_gains(target: Any, gains: Gains) -> None:
    target.k_p, target.k_v = float(gains.k_p), float(gains.k_v)
    target.k_p_rot, target.k_v_rot = float(gains.k_p_rot), float(gains.k_v_rot)


#: Built code per (target, SHA-256 of the printed text) in this process: a run after the first
#: with the same arms reuses it instead of compiling again (about 2.5 s for the C).
_BUILT: dict[tuple[str, str], Any] = {}


def _field_values(values: np.ndarray, n: int) -> np.ndarray:
    """``values`` as n contiguous doubles for an input field of the step (else ValueError)."""
    src = np.ascontiguousarray(values, dtype=np.float64)
    if src.shape != (n,):
        raise ValueError(f"{src.shape} values for a field of {n} doubles")
    return src


class _CBackend:
    def __init__(self, model: ControllerModel, folder: Path,
                 sources: ControllerCSources | None = None) -> None:
        sources = print_controller_c(model) if sources is None else sources
        key = ("c", hashlib.sha256((sources.header + sources.source).encode()).hexdigest())
        if key not in _BUILT:
            _BUILT[key] = build_unit(sources, folder,
                                     module=f"_{sources.prefix}_cffi_{key[1][:16]}")
        self.ffi, self.lib = _BUILT[key]
        self.prefix = sources.prefix
        self.step = getattr(self.lib, f"{self.prefix}_step")
        self.advance = getattr(self.lib, f"{self.prefix}_advance")
        self.group_reference = getattr(self.lib, f"{self.prefix}_group_reference")
        self.follow = getattr(self.lib, f"{self.prefix}_follow")
        self.estimate = getattr(self.lib, f"{self.prefix}_estimate")

    def new(self, struct: str) -> Any:
        return self.ffi.new(f"{self.prefix}_{struct} *")

    def doubles(self, n: int) -> Any:
        return self.ffi.new(f"double[{n}]")

    def put(self, field: Any, values: np.ndarray, n: int) -> None:
        # one copy of the n doubles: the step's inputs are written every cycle
        self.ffi.memmove(field, _field_values(values, n), 8 * n)

    def take(self, field: Any, n: int) -> np.ndarray:
        return np.array(self.ffi.unpack(field, n))


class _PyBackend:
    def __init__(self, model: ControllerModel, folder: Path, text: str | None = None) -> None:
        text = print_controller_python(model) if text is None else text
        key = ("python", hashlib.sha256(text.encode()).hexdigest())
        if key not in _BUILT:
            path = folder / f"ep_{model.name}_controller.py"
            folder.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            name = f"_generated_controller_{model.name}_{key[1][:16]}"
            spec = importlib.util.spec_from_file_location(name, path)
            assert spec is not None and spec.loader is not None
            module = importlib.util.module_from_spec(spec)
            sys.modules[name] = module
            spec.loader.exec_module(module)
            _BUILT[key] = module
        self.module = _BUILT[key]
        self.step = self.module.step
        self.advance = self.module.advance
        self.group_reference = self.module.group_reference
        self.follow = self.module.follow
        self.estimate = self.module.estimate

    def new(self, struct: str) -> Any:
        return getattr(self.module, struct)()

    def doubles(self, n: int) -> Any:
        return [0.0] * n

    def put(self, field: Any, values: np.ndarray, n: int) -> None:
        src = _field_values(values, n)
        for i in range(n):
            field[i] = float(src[i])

    def take(self, field: Any, n: int) -> np.ndarray:
        return np.array([field[i] for i in range(n)])


@dataclass(frozen=True)
class GroupState:
    """The generated common reference between two cycles (the ``<prefix>_group_state``).

    Attributes
    ----------
    c, c_dot, c_ddot : float
        The common reference [m], its rate [m/s] and its acceleration [m/s²].
    capped : bool
        Whether the slowest arm held it back.
    pacer : int
        The slowest arm while capped, else -1.
    pacer_reference : tuple of 3 float
        The pacer's own (s [m], v [m/s], a [m/s²]) while capped, else zeros.
    flags : int
        0, or the advance's flags (``FLAG_BAD_INPUT``, ``FLAG_NONFINITE``: the state held).
    """

    c: float
    c_dot: float
    c_ddot: float
    capped: bool
    pacer: int
    pacer_reference: tuple[float, float, float]
    flags: int = 0


class GeneratedController:
    """The generated C or Python controller of a set of arms.

    Parameters
    ----------
    models : sequence of Puma560
        The controller's models of the arms, without payload (the runner's ``base_models``).
    names : sequence of str
        The arms' names, in the same order.
    target : {"c", "python"}
        Which printer's code runs.
    folder : Path, optional
        Where the code is written and built (default a new temporary folder).
    name : str
        The description's name.
    code : ControllerCSources or str, optional
        Code to build instead of what the printers give for the description: the C
        sources (target ``c``) or the module's text (``python``), e.g. files read from a
        folder ``eventplan codegen`` wrote, or a mutant.
    target_region : TargetRegion, optional
        Where a located vision target may be (printed into the code; default none).

    Examples
    --------
    >>> from verification.robot import puma560
    >>> ctl = GeneratedController([puma560()], ["arm1"], "python")
    >>> robot = puma560()
    >>> tau, saturated = ctl.hold_torque(0, robot.fkine(robot.qn), Gains(36, 12, 400, 40),
    ...                                  robot.qn, np.zeros(6))
    >>> bool(np.allclose(tau, robot.gravload(robot.qn))), saturated
    (True, False)
    """

    def __init__(self, models: Sequence[Puma560], names: Sequence[str], target: str = "c",
                 folder: Path | None = None, name: str = "carry", *,
                 code: ControllerCSources | str | None = None,
                 target_region: TargetRegion | None = None) -> None:
        if target not in TARGETS:
            raise ValueError(f"target {target!r} should be one of {TARGETS}")
        self.model = describe(models, names, name, target_region=target_region)
        self.target = target
        folder = Path(tempfile.mkdtemp(prefix="eventplan-codegen-")) if folder is None else folder
        if code is not None and isinstance(code, str) != (target == "python"):
            raise ValueError(f"code for target {target!r} should be "
                             f"{'the module text' if target == 'python' else 'C sources'}")
        self.backend: _CBackend | _PyBackend = (
            _CBackend(self.model, folder / "c", code if isinstance(code, ControllerCSources)
                      else None)
            if target == "c" else
            _PyBackend(self.model, folder / "python", code if isinstance(code, str) else None))
        n = len(models)
        self.loads = [self.backend.new("load") for _ in range(n)]
        for i, m in enumerate(models):
            self.set_payload(i, m)
        self.inputs = self.backend.new("inputs")
        self.outputs = self.backend.new("outputs")
        self.hold_data = self.backend.new("step_data")
        self._hold_gains: Gains | None = None  # what hold_data holds (Gains is frozen)
        self.last_flags = [0] * n
        self._steps: dict[tuple[int, int, Gains, Bias], tuple[ArmPath, Any, Any]] = {}
        self.n_max = self.model.n_arms
        self.group_prev = self.backend.new("group_state")
        self.group_out = self.backend.new("group_state")
        self.progress = self.backend.doubles(self.n_max)
        self.rates = self.backend.doubles(self.n_max)
        self.ref_out = self.backend.doubles(3)
        self.errors = self.backend.doubles(3 * self.n_max)
        self.directions = self.backend.doubles(3 * self.n_max)
        self.follow_out = self.backend.new("follow_state")
        self.progress_prev = self.backend.new("progress_state")
        self.progress_out = self.backend.new("progress_state")

    def set_payload(self, arm: int, model: Puma560) -> None:
        """Set an arm's link 6 from its model (with the held payload, or without one).

        Parameters
        ----------
        arm : int
            The arm's index.
        model : Puma560
            ``base_model.with_payload(...)``, as the runner keeps it.
        """
        data = link_six_data(model)
        load = self.loads[arm]
        load.mass = data.mass_kg
        for i in range(3):
            load.com[i] = float(data.com_m[i])
            for k in range(3):
                load.inertia[i][k] = float(data.inertia_kg_m2[i, k])

    def _step_struct(self, path: ArmPath, gains: Gains, bias: Bias,
                     time_profile: Profile | None = None) -> Any:
        key = (id(path), id(time_profile), gains, bias)
        cached = self._steps.get(key)
        if cached is not None and cached[0] is path and cached[1] is time_profile:
            return cached[2]
        if len(self._steps) > 16:
            self._steps.clear()
        struct = self.backend.new("step_data")
        _fill_step(struct, arm_step_data(path, gains, bias, time_profile))
        # the path and the profile are kept: their ids are not reused while cached
        self._steps[key] = (path, time_profile, struct)
        return struct

    def _run(self, arm: int, p: Any, mode: int, q_rad: np.ndarray, qd_rad_s: np.ndarray,
             target_m: np.ndarray | None = None) -> tuple[np.ndarray, bool]:
        inp, out = self.inputs, self.outputs
        backend = self.backend
        inp.mode = mode
        backend.put(inp.q, q_rad, 6)
        backend.put(inp.qd, qd_rad_s, 6)
        inp.has_target = int(target_m is not None)
        backend.put(inp.target, _ZEROS3 if target_m is None else target_m, 3)
        flags = int(backend.step(arm, self.loads[arm], p, inp, out))
        if 0 <= arm < len(self.last_flags):
            self.last_flags[arm] = flags
        return backend.take(out.tau, 6), bool(out.saturated)

    def event_torque(self, arm: int, path: ArmPath, gains: Gains, bias: Bias,
                     q_rad: np.ndarray, qd_rad_s: np.ndarray,
                     target_m: np.ndarray | None = None) -> tuple[np.ndarray, bool]:
        """Eq. 6–7 on a path: s measured from the arm, the profile and the bias.

        Parameters
        ----------
        arm : int
            The arm's index.
        path : ArmPath
            The step's path.
        gains : Gains
            The event's gains.
        bias : Bias
            The event's bias.
        q_rad : np.ndarray, shape (6,), rad
            Measured joint angles.
        qd_rad_s : np.ndarray, shape (6,), rad/s
            Measured joint rates.
        target_m : np.ndarray, shape (3,), m, optional
            The located vision target the path was planned from (checked by the step).

        Returns
        -------
        tau_n_m : np.ndarray, shape (6,), N m
            The torques, saturated.
        saturated : bool
            Whether a joint was clipped.
        """
        return self._run(arm, self._step_struct(path, gains, bias), MODE_EVENT, q_rad, qd_rad_s,
                         target_m)

    def reference_torque(self, arm: int, path: ArmPath, ref: Reference, gains: Gains,
                         q_rad: np.ndarray, qd_rad_s: np.ndarray,
                         target_m: np.ndarray | None = None,
                         follow_m: np.ndarray | None = None) -> tuple[np.ndarray, bool]:
        """A given reference on a path (the common reference, or the time-based one).

        Parameters
        ----------
        arm : int
            The arm's index.
        path : ArmPath
            The step's path.
        ref : Reference
            s [m], its rate [m/s] and acceleration [m/s²].
        gains : Gains
            The event's gains.
        q_rad : np.ndarray, shape (6,), rad
        qd_rad_s : np.ndarray, shape (6,), rad/s
        target_m : np.ndarray, shape (3,), m, optional
            The located vision target the path was planned from (checked by the step).
        follow_m : np.ndarray, shape (3,), m, optional
            Added to the desired point (a follower's offset, the step's ``follow``).

        Returns
        -------
        tau_n_m : np.ndarray, shape (6,), N m
        saturated : bool
        """
        self.inputs.ref_s, self.inputs.ref_v, self.inputs.ref_a = ref.s, ref.v, ref.a
        # only the reference mode reads the offset: the other modes' calls do not set it
        self.backend.put(self.inputs.follow, _ZEROS3 if follow_m is None else follow_m, 3)
        return self._run(arm, self._step_struct(path, gains, _NO_BIAS), MODE_REFERENCE, q_rad,
                         qd_rad_s, target_m)

    def time_torque(self, arm: int, path: ArmPath, time_profile: Profile, t_s: float,
                    gains: Gains, q_rad: np.ndarray, qd_rad_s: np.ndarray,
                    target_m: np.ndarray | None = None) -> tuple[np.ndarray, bool]:
        """Eq. 5: the path's profile planned in time, read ``t_s`` into the step.

        The generated step computes what ``time_reference(t_s, time_profile)`` and
        ``task_acceleration(..., event_based=False)`` compute.

        Parameters
        ----------
        arm : int
            The arm's index.
        path : ArmPath
            The step's path.
        time_profile : Profile
            The path's length planned with a finite duration (start-speed regularisation).
        t_s : float
            Time since the step started [s].
        gains : Gains
            The event's gains.
        q_rad : np.ndarray, shape (6,), rad
        qd_rad_s : np.ndarray, shape (6,), rad/s
        target_m : np.ndarray, shape (3,), m, optional
            The located vision target the path was planned from (checked by the step).

        Returns
        -------
        tau_n_m : np.ndarray, shape (6,), N m
        saturated : bool
        """
        self.inputs.t_s = float(t_s)
        return self._run(arm, self._step_struct(path, gains, _NO_BIAS, time_profile), MODE_TIME,
                         q_rad, qd_rad_s, target_m)

    def hold_torque(self, arm: int, pose: np.ndarray, gains: Gains, q_rad: np.ndarray,
                    qd_rad_s: np.ndarray, target_m: np.ndarray | None = None
                    ) -> tuple[np.ndarray, bool]:
        """Hold a tool pose at rest (``hold_acceleration``).

        Parameters
        ----------
        arm : int
            The arm's index.
        pose : np.ndarray, shape (4, 4)
            The pose held (world, translation in m).
        gains : Gains
            The gains of the hold.
        q_rad : np.ndarray, shape (6,), rad
        qd_rad_s : np.ndarray, shape (6,), rad/s
        target_m : np.ndarray, shape (3,), m, optional
            The located vision target of the step this hold stands in for (checked).

        Returns
        -------
        tau_n_m : np.ndarray, shape (6,), N m
        saturated : bool
        """
        pose = np.asarray(pose, dtype=float)
        if pose.shape != (4, 4):
            raise ValueError(f"a held pose of shape {pose.shape}, should be (4, 4)")
        backend, inp = self.backend, self.inputs
        backend.put(inp.hold_p, pose[:3, 3], 3)
        for i in range(3):
            backend.put(inp.hold_r[i], pose[i, :3], 3)
        if gains is not self._hold_gains:
            _fill_gains(self.hold_data, gains)
            self._hold_gains = gains
        return self._run(arm, self.hold_data, MODE_HOLD, q_rad, qd_rad_s, target_m)

    def group_struct(self, data: GroupData) -> Any:
        """The ``group_data`` struct of a synchronised step, filled.

        Parameters
        ----------
        data : GroupData
            At most ``N_ARMS`` arms.

        Returns
        -------
        Any
            The struct (a cffi pointer, or the generated Python class's instance).
        """
        struct = self.backend.new("group_data")
        _fill_group(struct, data, self.n_max)
        return struct

    def _set_state(self, target: Any, state: GroupState) -> None:
        target.c, target.c_dot, target.c_ddot = state.c, state.c_dot, state.c_ddot
        target.capped, target.pacer = int(state.capped), int(state.pacer)
        target.pacer_s, target.pacer_v, target.pacer_a = state.pacer_reference

    def advance(self, group: Any, state: GroupState, progress: np.ndarray,
                rates: np.ndarray, n: int | None = None) -> GroupState:
        """One cycle of the generated common reference (``<prefix>_advance``).

        Parameters
        ----------
        group : Any
            From :meth:`group_struct`.
        state : GroupState
            The state after the last cycle.
        progress : np.ndarray, shape (n,), m
            Each arm's measured s_i (at most ``N_ARMS`` are passed).
        rates : np.ndarray, shape (n,), m/s
            Each arm's measured ds_i/dt.
        n : int, optional
            The count passed to the generated code (default ``len(progress)``; a test
            passes a wrong one).

        Returns
        -------
        GroupState
            Advanced, or the state held with the flags.
        """
        count = len(progress) if n is None else n
        for i in range(min(len(progress), self.n_max)):
            self.progress[i] = float(progress[i])
            self.rates[i] = float(rates[i])
        self._set_state(self.group_prev, state)
        out = self.group_out
        flags = int(self.backend.advance(group, self.group_prev, self.progress, self.rates,
                                         count, out))
        return GroupState(c=out.c, c_dot=out.c_dot, c_ddot=out.c_ddot, capped=bool(out.capped),
                          pacer=int(out.pacer),
                          pacer_reference=(out.pacer_s, out.pacer_v, out.pacer_a), flags=flags)

    def group_reference(self, group: Any, state: GroupState, arm: int
                        ) -> tuple[tuple[float, float, float], int]:
        """Arm i's reference from the generated state (``<prefix>_group_reference``).

        Parameters
        ----------
        group : Any
            From :meth:`group_struct`.
        state : GroupState
        arm : int
            The arm's position in the action set.

        Returns
        -------
        ref : tuple of 3 float
            s [m], v [m/s], a [m/s²] in the arm's path coordinate (zeros for a bad arm).
        flags : int
            0, or ``FLAG_BAD_INPUT``.
        """
        self._set_state(self.group_prev, state)
        flags = int(self.backend.group_reference(group, self.group_prev, arm, self.ref_out))
        return (self.ref_out[0], self.ref_out[1], self.ref_out[2]), flags

    def follow(self, previous: int, errors: np.ndarray, directions: np.ndarray,
               engage_m: float, release_m: float, n: int | None = None
               ) -> tuple[int, tuple[float, float, float], int]:
        """The generated follow rule (``<prefix>_follow``).

        Parameters
        ----------
        previous : int
            The last cycle's leader (-1: none).
        errors : np.ndarray, shape (n, 3), m
            Each arm's ``X - X_d`` (at most ``N_ARMS`` rows are passed).
        directions : np.ndarray, shape (n, 3)
            Each arm's path direction (unit, or zeros for a turn alone).
        engage_m, release_m : float
            The rule's thresholds [m].
        n : int, optional
            The count passed (default ``len(errors)``; a test passes a wrong one).

        Returns
        -------
        leader : int
            -1: none.
        offset : tuple of 3 float
            What the followers add to their desired points [m].
        flags : int
        """
        e = np.asarray(errors, dtype=float)
        t = np.asarray(directions, dtype=float)
        count = len(e) if n is None else n
        for i in range(min(len(e), self.n_max)):
            for k in range(3):
                self.errors[3 * i + k] = float(e[i, k])
                self.directions[3 * i + k] = float(t[i, k])
        out = self.follow_out
        flags = int(self.backend.follow(self.errors, self.directions, count, previous,
                                        engage_m, release_m, out))
        return int(out.leader), (out.offset[0], out.offset[1], out.offset[2]), flags

    def estimate(self, previous: tuple[np.ndarray, np.ndarray] | None, measured: np.ndarray,
                 rates: np.ndarray, gain: float, dt_s: float, n: int | None = None
                 ) -> tuple[np.ndarray, np.ndarray, int]:
        """The generated progress estimate (``<prefix>_estimate``).

        Parameters
        ----------
        previous : (np.ndarray, np.ndarray) or None
            The last cycle's estimated s_i [m] and rates [m/s]; None at the step's first
            cycle.
        measured : np.ndarray, shape (n,), m
            Each arm's measured s_i (at most ``N_ARMS`` are passed).
        rates : np.ndarray, shape (n,), m/s
            Each arm's measured ds_i/dt.
        gain : float
            How far the estimate is drawn to the measured s [-].
        dt_s : float
            The control period [s].
        n : int, optional
            The count passed (default ``len(measured)``; a test passes a wrong one).

        Returns
        -------
        s : np.ndarray, shape (n,), m
            The estimate (the previous one held on a flag).
        rate : np.ndarray, shape (n,), m/s
        flags : int
        """
        count = len(measured) if n is None else n
        prev, out = self.progress_prev, self.progress_out
        prev.started = 0 if previous is None else 1
        for i in range(self.n_max):
            prev.s[i] = 0.0 if previous is None or i >= len(previous[0]) else float(previous[0][i])
            prev.rate[i] = (0.0 if previous is None or i >= len(previous[1])
                            else float(previous[1][i]))
        for i in range(min(len(measured), self.n_max)):
            self.progress[i] = float(measured[i])
            self.rates[i] = float(rates[i])
        flags = int(self.backend.estimate(self.progress, self.rates, count, gain, dt_s,
                                          prev, out))
        k = min(len(measured), self.n_max)
        return (np.array([out.s[i] for i in range(k)]),
                np.array([out.rate[i] for i in range(k)]), flags)

    def output(self) -> dict[str, Any]:
        """The last call's outputs (torques, task acceleration, twist, s, reference, flags).

        Returns
        -------
        dict
            Plain floats and lists.
        """
        out = self.outputs
        return {"tau": [out.tau[i] for i in range(6)], "u": [out.u[i] for i in range(6)],
                "twist": [out.twist[i] for i in range(6)],
                "position": [out.position[i] for i in range(3)], "s": out.s,
                "ref": (out.ref_s, out.ref_v, out.ref_a), "saturated": bool(out.saturated),
                "flags": int(out.flags)}


@dataclass(frozen=True, eq=False)
class Command:
    """What :meth:`GeneratedPipeline.task_acceleration` or ``hold_acceleration`` returns in
    place of ``u``: the data the generated step needs to compute u itself.

    Attributes
    ----------
    kind : str
        ``"event"``, ``"time"``, ``"reference"`` or ``"hold"``.
    gains : Gains
    path : ArmPath or None
    ref : Reference or None
        The reference the caller computed (kinds "reference"; also kept for "event", "time").
    bias : Bias or None
        Kind "event".
    time_profile : Profile or None
        Kind "time".
    t_s : float
        Kind "time": time since the step started [s].
    pose : np.ndarray, shape (4, 4), or None
        Kind "hold".
    target_m : np.ndarray, shape (3,), m, or None
        The located vision target the step was planned from (any kind), for the step's check.
    follow_m : np.ndarray, shape (3,), m, or None
        Kind "reference": a follower's offset of the desired point.
    """

    kind: str
    gains: Gains
    path: ArmPath | None = None
    ref: Reference | None = None
    bias: Bias | None = None
    time_profile: Profile | None = None
    t_s: float = 0.0
    pose: np.ndarray | None = None
    target_m: np.ndarray | None = None
    follow_m: np.ndarray | None = None


class GeneratedPipeline:
    """The reference pipeline's nine calls, answered by the generated controller.

    The runner calls ``arm_state``, then ``event_reference`` or ``time_reference`` (or
    ``estimate_progress``, ``advance`` and ``follow`` for a synchronised step, and builds a
    :class:`Reference` from the common reference), ``task_acceleration`` or
    ``hold_acceleration``, and ``arm_torque``, with the signatures of
    :mod:`eventplan.controller.law`. Here the two reference calls return the same
    :class:`Reference` (computed by the reference code: the runner reads it) and remember
    where it came from; ``task_acceleration`` and ``hold_acceleration`` return a
    :class:`Command` instead of u; ``arm_torque(model, state, command)`` runs the generated
    step, which recomputes the kinematics, the reference and u from q and qd, and returns
    ``(tau, saturated)``. The arm is recognised by its model's base; a model not seen before
    (a new payload) sets the arm's link 6.

    Parameters
    ----------
    models : sequence of Puma560
        The arms' models without payload (the runner's ``base_models``).
    names : sequence of str
        The arms' names.
    target : {"c", "python"}
        Which generated code runs.
    folder : Path, optional
        Where it is built.
    target_region : TargetRegion, optional
        The task's region of the vision target, printed into the code (default none).
    """

    def __init__(self, models: Sequence[Puma560], names: Sequence[str], target: str = "c",
                 folder: Path | None = None, *,
                 target_region: TargetRegion | None = None) -> None:
        self.controller = GeneratedController(models, names, target, folder,
                                              target_region=target_region)
        self.target_region = target_region
        self.bases = [np.asarray(m.base) for m in models]
        self._origin: dict[int, tuple[Reference, str, Any, Any]] = {}
        self._loaded: list[Puma560 | None] = [None] * len(models)
        self._groups: dict[tuple[int, int, float, Bias, float], tuple[Any, Any, Any]] = {}
        self._arm_by_model: dict[int, tuple[Puma560, int]] = {}
        self._region_checked: TargetRegion | None = None  # the last region found the same
        self.last_group_flags = 0
        self.last_follow_flags = 0
        self.last_progress_flags = 0

    arm_state = staticmethod(_law.arm_state)

    @property
    def last_flags(self) -> list[int]:
        """Each arm's flags of its last generated step (``SAFE_STOP_MASK``: a safe stop)."""
        return self.controller.last_flags

    def event_reference(self, path: ArmPath, s: float, bias_gains: Bias) -> Reference:
        """A token for eq. 6–7 at the measured s, remembered as such.

        The generated step's event mode measures s and evaluates the profile and the bias
        itself from q and qd, so the reference is not evaluated here: its rate and
        acceleration are NaN, which any use outside the generated step would carry into
        its result.

        Parameters
        ----------
        path : ArmPath
        s : float
            Measured action reference [m].
        bias_gains : Bias

        Returns
        -------
        Reference
            ``s`` and NaN rate and acceleration.
        """
        del path
        ref = Reference(s=float(s), v=math.nan, a=math.nan)
        self._remember(ref, "event", bias_gains, None)
        return ref

    def time_reference(self, t_s: float, time_profile: Profile) -> Reference:
        """:func:`eventplan.controller.law.time_reference`, remembered as eq. 5.

        Parameters
        ----------
        t_s : float
            Time since the step started [s].
        time_profile : Profile

        Returns
        -------
        Reference
        """
        ref = _law.time_reference(t_s, time_profile)
        self._remember(ref, "time", t_s, time_profile)
        return ref

    def advance(self, group: GroupReference, progress: np.ndarray, rates: np.ndarray,
                gains: Gains, bias_gains: Bias, dt_s: float) -> GroupReference:
        """:func:`eventplan.controller.sync.advance`, computed by the generated code.

        Parameters
        ----------
        group : GroupReference
            The reference after the last cycle.
        progress : np.ndarray, shape (n_arms,)
            Each arm's measured s_i, in ``action.robots`` order [m].
        rates : np.ndarray, shape (n_arms,)
            Each arm's measured ds_i/dt [m/s].
        gains : Gains
            The event's gains (k_v of the field).
        bias_gains : Bias
            The event's bias.
        dt_s : float
            The control period [s].

        Returns
        -------
        GroupReference
            Built from the generated state; on a flag (``last_group_flags``) the state held.
        """
        key = (id(group.action), id(group.profile), float(gains.k_v), bias_gains, float(dt_s))
        cached = self._groups.get(key)
        if cached is None or cached[0] is not group.action or cached[1] is not group.profile:
            if len(self._groups) > 16:
                self._groups.clear()
            data = sync_group_data(group, gains, bias_gains, dt_s)
            # the action set and the profile are kept: their ids are not reused while cached
            cached = (group.action, group.profile, self.controller.group_struct(data))
            self._groups[key] = cached
        pacer_ref = group.pacer_reference
        state = GroupState(
            c=group.c, c_dot=group.c_dot, c_ddot=group.c_ddot, capped=group.capped,
            pacer=-1 if group.pacer is None else group.pacer,
            pacer_reference=(0.0, 0.0, 0.0) if pacer_ref is None else
            (pacer_ref.s, pacer_ref.v, pacer_ref.a))
        out = self.controller.advance(cached[2], state, np.asarray(progress, dtype=float),
                                      np.asarray(rates, dtype=float))
        self.last_group_flags = out.flags
        if out.flags:
            return group
        if not out.capped:
            return GroupReference(action=group.action, profile=group.profile, c=out.c,
                                  c_dot=out.c_dot, c_ddot=out.c_ddot, capped=False)
        s, v, a = out.pacer_reference
        return GroupReference(action=group.action, profile=group.profile, c=out.c,
                              c_dot=out.c_dot, c_ddot=out.c_ddot, capped=True, pacer=out.pacer,
                              pacer_reference=Reference(s=s, v=v, a=a))

    def estimate_progress(self, previous: ProgressEstimate | None, measured: np.ndarray,
                          rates: np.ndarray, dt_s: float) -> ProgressEstimate:
        """:func:`eventplan.controller.sync.estimate_progress`, computed by the generated code.

        Parameters
        ----------
        previous : ProgressEstimate or None
            The estimate of the last cycle; None at the step's first cycle.
        measured : np.ndarray, shape (n_arms,)
            Each arm's measured s_i this cycle [m].
        rates : np.ndarray, shape (n_arms,)
            Each arm's measured ds_i/dt this cycle [m/s].
        dt_s : float
            The control period [s].

        Returns
        -------
        ProgressEstimate
            On a flag (``last_progress_flags``: a measurement not finite) the previous
            estimate held, or at the first cycle the measurements as given (the reference's
            first estimate), which the advance then flags.
        """
        s, rate, flags = self.controller.estimate(
            None if previous is None else (previous.s, previous.rate), measured, rates,
            PROGRESS_GAIN, dt_s)
        self.last_progress_flags = flags
        if flags:
            if previous is not None:
                return previous
            return ProgressEstimate(s=np.array(measured, dtype=float),
                                    rate=np.array(rates, dtype=float))
        return ProgressEstimate(s=s, rate=rate)

    def follow(self, previous: int | None, errors: np.ndarray, directions: np.ndarray
               ) -> Follow:
        """:func:`eventplan.controller.sync.follow`, computed by the generated code.

        Parameters
        ----------
        previous : int or None
            The last cycle's leader.
        errors : np.ndarray, shape (n_arms, 3)
            Each arm's ``X - X_d`` [m, world].
        directions : np.ndarray, shape (n_arms, 3)
            Each arm's path direction (unit, or zeros for a turn alone) [world].

        Returns
        -------
        Follow
            No leader on a flag (``last_follow_flags``).
        """
        leader, offset, flags = self.controller.follow(
            -1 if previous is None else previous, errors, directions, FOLLOW_ENGAGE_M,
            FOLLOW_RELEASE_M)
        self.last_follow_flags = flags
        return Follow(leader=None if leader < 0 else leader, offset_m=np.array(offset))

    def _remember(self, ref: Reference, kind: str, a: Any, b: Any) -> None:
        if len(self._origin) > 64:
            self._origin.clear()
        self._origin[id(ref)] = (ref, kind, a, b)

    def task_acceleration(self, path: ArmPath, ref: Reference, state: _law.ArmState,
                          gains: Gains, *, event_based: bool = True,
                          target: LocatedTarget | None = None,
                          follow_m: np.ndarray | None = None) -> Command:
        """The command for a path step (in place of ``task_acceleration``'s u).

        Parameters
        ----------
        path : ArmPath
        ref : Reference
            From :meth:`event_reference`, :meth:`time_reference` or the common reference.
        state : ArmState
            Unused: the generated step measures the state itself.
        gains : Gains
        event_based : bool
            The law's formula is the same; the reference's origin decides the mode. A
            reference from :meth:`event_reference` runs the event mode, the one that applies
            the path's bound on the velocity reference (as the reference does for
            ``event_based`` with ``speed_limit_m_s``); any other reference with
            ``event_based`` on a path with a limit is refused.
        target : LocatedTarget, optional
            The located target the path was planned from: its position goes to the
            generated step, which checks it against the region printed into it.
        follow_m : np.ndarray, shape (3,), optional
            A follower's offset of the desired point [m]: the step's reference mode takes it.

        Returns
        -------
        Command

        Raises
        ------
        ValueError
            A given reference, ``event_based``, on a path with ``speed_limit_m_s``; an
            offset with a reference that is not given (eq. 6–7 at the measured s, or eq. 5).
        """
        del state
        target_m = self._target_of(target)
        origin = self._origin.get(id(ref))
        if origin is not None and origin[0] is ref:
            if follow_m is not None:
                raise ValueError("a follower's offset with a reference the generated step "
                                 "computes itself: only a given reference takes one")
            _, kind, a, b = origin
            if kind == "event":
                return Command("event", gains, path, ref, bias=a, target_m=target_m)
            if b is not None and b.length_m == path.s_f:
                return Command("time", gains, path, ref, time_profile=b, t_s=a,
                               target_m=target_m)
        if event_based and path.speed_limit_m_s is not None:
            raise ValueError("a given reference for the event-based law on a path with "
                             "speed_limit_m_s: the generated step bounds the velocity "
                             "reference in its event mode only (the runner plans a "
                             "synchronised step's paths without a limit)")
        return Command("reference", gains, path, ref, target_m=target_m,
                       follow_m=None if follow_m is None else np.asarray(follow_m, dtype=float))

    def _target_of(self, target: LocatedTarget | None) -> np.ndarray | None:
        if target is None:
            return None
        mine, theirs = self.target_region, target.region
        if theirs is not None and theirs is self._region_checked:
            return np.asarray(target.position_m, dtype=float)
        if (mine is None) != (theirs is None) or (
                mine is not None and theirs is not None
                and not (np.array_equal(mine.min_m, theirs.min_m)
                         and np.array_equal(mine.max_m, theirs.max_m))):
            raise ValueError("the located target's region is not the one printed into the "
                             "generated controller (generated from another task?)")
        self._region_checked = theirs  # a TargetRegion is frozen: checked once per object
        return np.asarray(target.position_m, dtype=float)

    def hold_acceleration(self, pose: np.ndarray, state: _law.ArmState, gains: Gains,
                          target: LocatedTarget | None = None) -> Command:
        """The command for a hold (in place of ``hold_acceleration``'s u).

        Parameters
        ----------
        pose : np.ndarray, shape (4, 4)
        state : ArmState
            Unused.
        gains : Gains
        target : LocatedTarget, optional
            The located target of the step the hold stands in for (checked by the step).

        Returns
        -------
        Command
        """
        del state
        return Command("hold", gains, pose=np.asarray(pose, dtype=float),
                       target_m=self._target_of(target))

    def _arm_of(self, model: Puma560) -> int:
        """The arm whose base ``model`` has (a payload gives a new model, same base)."""
        known = self._arm_by_model.get(id(model))
        if known is not None and known[0] is model:
            return known[1]
        arm = next(i for i, base in enumerate(self.bases) if np.array_equal(base, model.base))
        if len(self._arm_by_model) > 16:
            self._arm_by_model.clear()
        self._arm_by_model[id(model)] = (model, arm)
        return arm

    def arm_torque(self, model: Puma560, state: _law.ArmState, command: Command
                   ) -> tuple[np.ndarray, bool]:
        """The generated step: torques for a command, saturated.

        Parameters
        ----------
        model : Puma560
            The arm's model (payload included while it holds the workpiece).
        state : ArmState
            The measured state (its q and qd are the step's inputs).
        command : Command

        Returns
        -------
        tau_n_m : np.ndarray, shape (6,), N m
        saturated : bool
        """
        arm = self._arm_of(model)
        if self._loaded[arm] is not model:
            self.controller.set_payload(arm, model)
            self._loaded[arm] = model
        ctl, q, qd, target_m = self.controller, state.q_rad, state.qd_rad_s, command.target_m
        if command.kind == "hold":
            assert command.pose is not None
            return ctl.hold_torque(arm, command.pose, command.gains, q, qd, target_m)
        assert command.path is not None and command.ref is not None
        if command.kind == "event":
            assert command.bias is not None
            return ctl.event_torque(arm, command.path, command.gains, command.bias, q, qd,
                                    target_m)
        if command.kind == "time":
            assert command.time_profile is not None
            return ctl.time_torque(arm, command.path, command.time_profile, command.t_s,
                                   command.gains, q, qd, target_m)
        return ctl.reference_torque(arm, command.path, command.ref, command.gains, q, qd,
                                    target_m, command.follow_m)


class GeneratedSupervisor:
    """:mod:`petrikit.supervisor`'s calls, decided by the generated supervisor.

    The runner starts an event for a transition that is enabled by the tokens no running
    event holds, and fires the transition when the event completes (SPEC §3). Here both
    decisions are the generated code's: :meth:`startable` asks the generated ``enabled``
    at the free marking (``marking - reserved``), and :meth:`complete` takes the marking
    the generated ``fire`` leaves. What the generated code does not hold, the bookkeeping
    of running events (which tokens each has reserved, what has fired), is
    :mod:`petrikit.supervisor`'s, so the states are the reference's
    :class:`~petrikit.supervisor.SupervisorState`.

    Parameters
    ----------
    net : PetriNet
        The net supervised.
    target : {"c", "python"}
        The generated C (built here through cffi) or the generated Python.
    folder : Path, optional
        Where it is built (default a new temporary folder).
    code : CSources or str, optional
        Code to build instead of what the printer gives for the net (e.g. a mutant).

    Attributes
    ----------
    decisions : int
        Calls of the generated ``enabled`` and ``fire`` so far.
    """

    def __init__(self, net: Any, target: str = "c", folder: Path | None = None, *,
                 code: Any = None) -> None:
        from codegen.build import build_c, load_python
        from codegen.c_printer import print_c
        from codegen.errors import CodegenError
        from codegen.py_printer import print_python
        from codegen.supervisor import supervisor_model_of
        from eventplan.cli_support import InputError

        if target not in TARGETS:
            raise ValueError(f"target {target!r} should be one of {TARGETS}")
        try:
            model = supervisor_model_of(net)
        except CodegenError as err:
            raise InputError(f"net {net.name!r}: {err}") from None
        if tuple(model.transition_ids) != tuple(net.transition_ids):
            raise ValueError(f"net {net.name!r}: the generated supervisor's transitions "
                             f"{model.transition_ids} are not the net's")
        folder = Path(tempfile.mkdtemp(prefix="eventplan-sup-")) if folder is None else folder
        if target == "c":
            self.code = build_c(print_c(model) if code is None else code, folder / "c")
        else:
            text = print_python(model) if code is None else code
            self.code = load_python(text, folder / "python" / f"{model.name}_supervisor.py")
        self.target = target
        self.decisions = 0

    def initial_state(self, net: Any) -> Any:
        """The supervisor at the generated code's initial marking, nothing running.

        Parameters
        ----------
        net : PetriNet

        Returns
        -------
        SupervisorState
        """
        from petrikit.supervisor import initial_state

        return initial_state(net, np.array(self.code.tokens(self.code.initial())))

    def startable(self, net: Any, state: Any) -> tuple[int, ...]:
        """The transitions the generated ``enabled`` allows at the free marking.

        Parameters
        ----------
        net : PetriNet
        state : SupervisorState

        Returns
        -------
        tuple of int
            In the net's order (as :func:`petrikit.supervisor.startable`).
        """
        free = self.code.marking(state.free)
        self.decisions += net.n_transitions
        return tuple(t for t in range(net.n_transitions) if self.code.enabled(free, t))

    def start(self, net: Any, state: Any, transition: str | int) -> Any:
        """Start an event: its input tokens reserved (:func:`petrikit.supervisor.start`).

        Parameters
        ----------
        net : PetriNet
        state : SupervisorState
        transition : str or int

        Returns
        -------
        SupervisorState
        """
        from petrikit.supervisor import start

        return start(net, state, transition)

    def complete(self, net: Any, state: Any, transition: str | int) -> Any:
        """Fire a running event's transition with the generated ``fire``.

        Parameters
        ----------
        net : PetriNet
        state : SupervisorState
        transition : str or int

        Returns
        -------
        SupervisorState
            The marking the generated code left; running, reserved and fired as
            :func:`petrikit.supervisor.complete` keeps them.

        Raises
        ------
        FiringError
            The generated ``fire`` refused the transition (its return code named).
        """
        from dataclasses import replace

        from petrikit.errors import FiringError
        from petrikit.net import TOKEN_DTYPE
        from petrikit.supervisor import complete

        t = net.transition_index(transition) if isinstance(transition, str) else transition
        marking = self.code.marking(state.marking)
        self.decisions += 1
        code = self.code.fire(marking, t)
        if code != 0:
            raise FiringError(f"the generated supervisor ({self.target}) refused to fire "
                              f"{net.transition_ids[t]} (code {code}) at {state.marking}")
        after = np.array(self.code.tokens(marking), dtype=TOKEN_DTYPE)
        after.setflags(write=False)
        return replace(complete(net, state, t), marking=after)
