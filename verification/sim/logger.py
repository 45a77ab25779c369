"""Per-step log of the two-arm world, saved as a compressed ``.npz`` file.

Arrays are preallocated for the planned number of steps; :meth:`StepLog.arrays` returns
the filled part. Every field has its unit in :data:`FIELDS`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from verification.sim.contacts import N_LINK_SLOTS
from verification.sim.errors import SimConfigError

#: name -> (shape per step, unit, meaning)
FIELDS: dict[str, tuple[tuple[int, ...], str, str]] = {
    "t": ((), "s", "simulation time at the end of the step"),
    "q": ((2, 6), "rad", "joint angles (true, after the step)"),
    "qd": ((2, 6), "rad/s", "joint rates"),
    "tau_cmd": ((2, 6), "N m", "torque the controller commanded"),
    "tau_applied": ((2, 6), "N m", "motor torque applied (commanded, saturated at tau_max)"),
    "tau_links": ((2, 6), "N m", "torque sent to PyBullet's rigid links (rotor inertia out)"),
    "tool_pos": ((2, 3), "m", "tool-frame origin, world"),
    "tool_quat": ((2, 4), "1", "tool-frame orientation, quaternion [x, y, z, w]"),
    "tool_vel": ((2, 6), "m/s, rad/s", "tool twist [v; omega], world"),
    "contact_force": ((2, N_LINK_SLOTS, 3), "N", "contact force per link, normal + friction (raw)"),
    "contact_force_filtered": ((2, N_LINK_SLOTS, 3), "N", "sliding median of contact_force"),
    "contact_torque_filtered": ((2, 6), "N m", "J^T F of the filtered contact forces"),
    "stick_force": ((2,), "N", "magnitude of the stick's contact force on each arm (raw)"),
    "grasp": ((2,), "1", "1 while the arm holds the workpiece"),
    "workpiece_pos": ((3,), "m", "workpiece centre, world"),
    "stick_tip": ((3,), "m", "tip of the stick (actual, not the hand's target; its parked "
                  "tip until the first push builds it), world"),
}


class StepLog:
    """Preallocated per-step arrays (a recorder at the I/O edge, not a value object).

    Parameters
    ----------
    n_steps : int
        Capacity.
    """

    def __init__(self, n_steps: int) -> None:
        if n_steps < 1:
            raise SimConfigError(f"log capacity {n_steps} steps should be >= 1")
        self.capacity = n_steps
        self.count = 0
        self._data = {name: np.zeros((n_steps, *shape)) for name, (shape, _, _) in FIELDS.items()}
        self.events: list[dict] = []

    def record(self, **values: Any) -> None:
        """Store one step; every field of :data:`FIELDS` must be given."""
        if self.count >= self.capacity:
            raise SimConfigError(f"log full: capacity {self.capacity} steps reached")
        missing = FIELDS.keys() - values.keys()
        if missing:
            raise SimConfigError(f"log record is missing {sorted(missing)}")
        k = self.count
        for name, value in values.items():
            self._data[name][k] = value
        self.count += 1

    def event(self, t: float, kind: str, **info) -> None:
        """Note a discrete event (grasp, release, vision fix, stick in/out).

        Parameters
        ----------
        t : float, s
            Simulated time.
        kind : str
            What happened (``"grasp"``, ``"stick_in"``, ...).
        **info
            JSON-ready details.
        """
        self.events.append({"t": float(t), "event": kind, **info})

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded steps.

        Returns
        -------
        dict[str, np.ndarray]
            One array per field of :data:`FIELDS`, first axis the steps.
        """
        return {name: arr[: self.count] for name, arr in self._data.items()}

    def save(self, path: str | Path) -> Path:
        """Write the log as a compressed ``.npz`` (events as a JSON string under ``events``).

        Parameters
        ----------
        path : str or Path
            ``.npz`` is appended when the name lacks it (numpy's rule).

        Returns
        -------
        Path
            The file written.
        """
        import json

        path = Path(path)
        payload: dict[str, Any] = {**self.arrays(), "events": np.array(json.dumps(self.events))}
        np.savez_compressed(path, **payload)
        return path if path.suffix == ".npz" else path.with_suffix(path.suffix + ".npz")


def load_log(path: str | Path) -> tuple[dict[str, np.ndarray], list[dict]]:
    """Read a log written by :meth:`StepLog.save`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    arrays : dict[str, np.ndarray]
    events : list of dict
    """
    import json

    with np.load(Path(path), allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files if k != "events"}
        events = json.loads(str(data["events"])) if "events" in data.files else []
    return arrays, events
