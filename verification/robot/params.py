"""Loading the PUMA 560 parameter file (``../shared/puma560/params.json``).

The file stores every number as ``{"value", "unit", "source"}``; this module turns the
default set into plain float64 arrays and validates them before anything is computed.
A copy of the file ships inside the package (``data/puma560_params.json``) so that an
installed toolkit works without ``../shared``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from verification.robot.errors import ParameterError

N_JOINTS = 6

#: The parameter file shipped with the package (identical to ``../shared/puma560/params.json``).
PACKAGED_PARAMS = Path(__file__).resolve().parent / "data" / "puma560_params.json"


@dataclass(frozen=True, eq=False)
class Puma560Params:
    """The default PUMA 560 parameter set as arrays (standard DH, SI units).

    Attributes
    ----------
    theta_offset, d, a, alpha : np.ndarray, shape (6,)
        DH row of each joint: offset [rad], d [m], a [m], alpha [rad];
        ``T(i-1,i) = Rz(q_i + theta_offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``.
    mass_kg : np.ndarray, shape (6,), kg
    com : np.ndarray, shape (6, 3), m
        Centre of mass of link i in DH frame {i}.
    inertia : np.ndarray, shape (6, 3, 3), kg m^2
        Inertia about the centre of mass, axes parallel to DH frame {i}.
    gear_ratio : np.ndarray, shape (6,), 1
        Motor angle / joint angle G (signed).
    motor_inertia : np.ndarray, shape (6,), kg m^2 (motor side)
    viscous_friction : np.ndarray, shape (6,), N m s/rad (motor side)
    coulomb_friction : np.ndarray, shape (6, 2), N m (motor side)
        ``[Tc+, Tc-]``; Tc+ applies for positive joint velocity.
    qlim : np.ndarray, shape (6, 2), rad
        Lower and upper joint limits.
    tau_max : np.ndarray, shape (6,), N m (joint side)
    gravity : np.ndarray, shape (3,), m/s^2
        Gravitational acceleration in frame {0}.
    poses : dict[str, np.ndarray]
        Named poses (``qz``, ``qr``, ``qn``, ``qs``), rad.
    simulation_notes : dict[int, dict]
        The file's notes on tensors PyBullet rejects, keyed by joint number (1-based).
    source : str
        Path of the file read.
    """

    theta_offset: np.ndarray
    d: np.ndarray
    a: np.ndarray
    alpha: np.ndarray
    mass_kg: np.ndarray
    com: np.ndarray
    inertia: np.ndarray
    gear_ratio: np.ndarray
    motor_inertia: np.ndarray
    viscous_friction: np.ndarray
    coulomb_friction: np.ndarray
    qlim: np.ndarray
    tau_max: np.ndarray
    gravity: np.ndarray
    poses: dict[str, np.ndarray] = field(default_factory=dict)
    simulation_notes: dict[int, dict] = field(default_factory=dict)
    source: str = ""


def _value(node: Any, where: str) -> Any:
    if not isinstance(node, dict) or "value" not in node:
        raise ParameterError(f"{where}: expected an object with a 'value' entry, got {node!r:.80}")
    return node["value"]


def _float(node: Any, where: str) -> float:
    value = _value(node, where)
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise ParameterError(f"{where} = {value!r} should be a finite number")
    return float(value)


def parse_params(data: dict, source: str = "<dict>") -> Puma560Params:
    """Build and validate :class:`Puma560Params` from the parsed JSON document.

    Parameters
    ----------
    data : dict
        The parsed content of ``params.json``.
    source : str
        Where it came from, for error messages.

    Returns
    -------
    Puma560Params

    Raises
    ------
    ParameterError
        If an entry is missing, not finite, or physically impossible (negative mass,
        a non-symmetric or indefinite inertia, lower limit not below upper limit,
        non-positive torque limit).
    """
    try:
        links = data["links"]
    except (KeyError, TypeError) as exc:
        raise ParameterError(f"{source}: no 'links' list") from exc
    if not isinstance(links, list) or len(links) != N_JOINTS:
        raise ParameterError(f"{source}: 'links' should list {N_JOINTS} joints, got "
                             f"{len(links) if isinstance(links, list) else type(links).__name__}")
    cols: dict[str, list] = {k: [] for k in (
        "theta_offset", "d", "a", "alpha", "mass", "com", "inertia", "gear_ratio",
        "motor_inertia", "viscous_friction", "coulomb_friction", "qlim", "tau_max")}
    notes: dict[int, dict] = {}
    try:
        for i, link in enumerate(links):
            w = f"{source}: links[{i}]"
            dh = link["dh"]
            for key in ("theta_offset", "d", "a", "alpha"):
                cols[key].append(_float(dh[key], f"{w}.dh.{key}"))
            cols["mass"].append(_float(link["mass"], f"{w}.mass"))
            cols["com"].append([_float(link["com"][k], f"{w}.com.{k}") for k in "xyz"])
            inr = {k: _float(link["inertia"][k], f"{w}.inertia.{k}")
                   for k in ("Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz")}
            cols["inertia"].append([[inr["Ixx"], inr["Ixy"], inr["Ixz"]],
                                    [inr["Ixy"], inr["Iyy"], inr["Iyz"]],
                                    [inr["Ixz"], inr["Iyz"], inr["Izz"]]])
            cols["gear_ratio"].append(_float(link["gear_ratio_G"], f"{w}.gear_ratio_G"))
            cols["motor_inertia"].append(_float(link["motor_inertia_Jm"], f"{w}.motor_inertia_Jm"))
            cols["viscous_friction"].append(
                _float(link["viscous_friction_B"], f"{w}.viscous_friction_B"))
            tc = link["coulomb_friction_Tc"]
            cols["coulomb_friction"].append([
                _float(tc["positive_velocity"], f"{w}.coulomb_friction_Tc.positive_velocity"),
                _float(tc["negative_velocity"], f"{w}.coulomb_friction_Tc.negative_velocity")])
            cols["qlim"].append([_float(link["qlim"]["lower"], f"{w}.qlim.lower"),
                                 _float(link["qlim"]["upper"], f"{w}.qlim.upper")])
            cols["tau_max"].append(_float(link["tau_max"], f"{w}.tau_max"))
            if "simulation_note" in link:
                notes[i + 1] = link["simulation_note"]
        poses = {name: np.asarray(_value(node, f"{source}: poses.{name}"), dtype=float)
                 for name, node in data.get("poses", {}).items()}
    except (KeyError, TypeError) as exc:
        raise ParameterError(f"{source}: missing entry {exc} in the parameter file") from exc
    arrays = {k: np.asarray(v, dtype=float) for k, v in cols.items()}
    for i in range(N_JOINTS):
        j = i + 1
        if arrays["mass"][i] < 0:
            raise ParameterError(f"mass of link {j} = {arrays['mass'][i]} kg should be >= 0")
        inertia = arrays["inertia"][i]
        if np.min(np.linalg.eigvalsh(inertia)) < -1e-12:
            raise ParameterError(f"inertia of link {j} has eigenvalues "
                                 f"{np.linalg.eigvalsh(inertia)} kg m^2; should be >= 0")
        lo, hi = arrays["qlim"][i]
        if not lo < hi:
            raise ParameterError(f"joint {j} limits [{lo}, {hi}] rad: lower should be < upper")
        if arrays["tau_max"][i] <= 0:
            raise ParameterError(f"tau_max of joint {j} = {arrays['tau_max'][i]} N m should be > 0")
        if arrays["motor_inertia"][i] < 0:
            raise ParameterError(f"motor inertia of joint {j} = {arrays['motor_inertia'][i]} "
                                 "kg m^2 should be >= 0")
    for name, pose in poses.items():
        if pose.shape != (N_JOINTS,):
            raise ParameterError(f"pose {name} has shape {pose.shape}, should be ({N_JOINTS},)")
    gravity = np.array([0.0, 0.0, -9.81])
    conv = data.get("conventions", {}).get("gravity", "")
    if conv and "-9.81" not in conv:
        raise ParameterError(f"{source}: gravity convention {conv!r} is not the [0, 0, -9.81] "
                             "m/s^2 this loader implements")
    for arr in arrays.values():
        arr.setflags(write=False)
    return Puma560Params(
        theta_offset=arrays["theta_offset"], d=arrays["d"], a=arrays["a"],
        alpha=arrays["alpha"], mass_kg=arrays["mass"], com=arrays["com"],
        inertia=arrays["inertia"], gear_ratio=arrays["gear_ratio"],
        motor_inertia=arrays["motor_inertia"], viscous_friction=arrays["viscous_friction"],
        coulomb_friction=arrays["coulomb_friction"], qlim=arrays["qlim"],
        tau_max=arrays["tau_max"], gravity=gravity, poses=poses, simulation_notes=notes,
        source=source)


def load_params(path: str | Path | None = None) -> Puma560Params:
    """Read a PUMA 560 parameter file (the packaged copy by default).

    Parameters
    ----------
    path : str or Path, optional
        A ``params.json`` in the format of ``../shared/puma560``; default
        :data:`PACKAGED_PARAMS`.

    Returns
    -------
    Puma560Params

    Raises
    ------
    ParameterError
        If the file cannot be read, is not JSON, or fails validation.

    Examples
    --------
    >>> p = load_params()
    >>> float(p.a[1])
    0.4318
    """
    path = Path(path) if path is not None else PACKAGED_PARAMS
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"cannot read the parameter file {path}: {exc.strerror}") from exc
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from exc
    return parse_params(data, source=str(path))
