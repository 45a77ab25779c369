"""The vision system: an overhead camera rendered by PyBullet's software renderer.

:func:`locate` renders the table (``ER_TINY_RENDERER``, works headless), takes the pixels
that the segmentation buffer marks as the workpiece, unprojects them with the depth
buffer into world points, keeps the top face (the points within 5 mm of the highest),
and reports the centre of that face moved down by half the known edge length, plus
seeded Gaussian noise of standard deviation ``CameraConfig.noise_m`` per axis.

Stated accuracy: the noise above, plus the image discretisation, which biases the
centroid by at most half a pixel footprint at the table (``pixel_footprint_m``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from trajgen.serialise import json_number, json_numbers
from verification.sim._pybullet import pybullet as p
from verification.sim.config import CameraConfig

TOP_FACE_BAND_M = 0.005


class VisionStatus(StrEnum):
    """Whether the camera saw the workpiece."""

    LOCATED = "located"
    NOT_VISIBLE = "not_visible"


@dataclass(frozen=True, eq=False)
class VisionEvent:
    """The "workpiece located" event of SPEC §3 (a token for P1).

    Attributes
    ----------
    status : VisionStatus
    t_s : float, s
        Time stamp of the event.
    position_m : np.ndarray or None, shape (3,), m
        Estimated centre of the workpiece (world), noise included.
    n_pixels : int
        Workpiece pixels in the segmentation mask.
    noise_m : float, m
        The standard deviation of the added noise.
    pixel_footprint_m : float, m
        Width of one pixel at the target plane.
    """

    status: VisionStatus
    t_s: float
    position_m: np.ndarray | None
    n_pixels: int
    noise_m: float
    pixel_footprint_m: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (docs/conventions.md; no position is ``null``).

        Returns
        -------
        dict
            The fields by name.
        """
        return {"status": str(self.status), "t_s": json_number(self.t_s),
                "position_m": None if self.position_m is None
                else json_numbers(self.position_m.tolist()),
                "n_pixels": self.n_pixels, "noise_m": json_number(self.noise_m),
                "pixel_footprint_m": json_number(self.pixel_footprint_m)}


def camera_matrices(cam: CameraConfig) -> tuple[list[float], list[float]]:
    """PyBullet view and projection matrices of a camera.

    Parameters
    ----------
    cam : CameraConfig

    Returns
    -------
    view, projection : list of float
        Column-major 4 x 4 matrices, 16 values each.
    """
    view = p.computeViewMatrix(list(cam.eye), list(cam.target), list(cam.up))
    proj = p.computeProjectionMatrixFOV(cam.fov_deg, cam.width_px / cam.height_px,
                                        cam.near_m, cam.far_m)
    return view, proj


def pixel_footprint(cam: CameraConfig) -> float:
    """Width of one pixel at the distance of ``cam.target``.

    Parameters
    ----------
    cam : CameraConfig

    Returns
    -------
    float, m
    """
    distance = float(np.linalg.norm(np.subtract(cam.target, cam.eye)))
    return 2.0 * distance * np.tan(np.radians(cam.fov_deg) / 2.0) / cam.height_px


def render(client: int, cam: CameraConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One frame of the camera from PyBullet's software renderer.

    Parameters
    ----------
    client : int
        PyBullet client id.
    cam : CameraConfig

    Returns
    -------
    rgb : np.ndarray, shape (h, w, 4), uint8
    depth : np.ndarray, shape (h, w)
        Depth buffer values in [0, 1].
    segmentation : np.ndarray, shape (h, w), int
        Body id per pixel (-1: none).
    """
    view, proj = camera_matrices(cam)
    _, _, rgb, depth, seg = p.getCameraImage(cam.width_px, cam.height_px, viewMatrix=view,
                                             projectionMatrix=proj,
                                             renderer=p.ER_TINY_RENDERER,
                                             physicsClientId=client)
    shape = (cam.height_px, cam.width_px)
    return (np.asarray(rgb, dtype=np.uint8).reshape(*shape, 4),
            np.asarray(depth, dtype=float).reshape(shape),
            np.asarray(seg, dtype=np.int64).reshape(shape))


def unproject(cam: CameraConfig, rows: np.ndarray, cols: np.ndarray,
              depth: np.ndarray) -> np.ndarray:
    """World points of pixels (row, col) with their depth-buffer values.

    Parameters
    ----------
    cam : CameraConfig
    rows, cols : np.ndarray, shape (k,)
        Pixel coordinates.
    depth : np.ndarray, shape (k,)
        Depth-buffer values in [0, 1].

    Returns
    -------
    np.ndarray, shape (k, 3), m
    """
    view, proj = camera_matrices(cam)
    V = np.asarray(view).reshape(4, 4).T
    P = np.asarray(proj).reshape(4, 4).T
    inv = np.linalg.inv(P @ V)
    x = (2.0 * cols + 1.0) / cam.width_px - 1.0
    y = 1.0 - (2.0 * rows + 1.0) / cam.height_px
    z = 2.0 * depth - 1.0
    ndc = np.stack([x, y, z, np.ones_like(x)])
    world = inv @ ndc
    return (world[:3] / world[3]).T


def locate(client: int, cam: CameraConfig, body: int, rng: np.random.Generator, t: float,
           edge_m: float | None = None) -> VisionEvent:
    """Estimate the position of ``body`` (a box of edge ``edge_m``) from one rendered frame.

    Parameters
    ----------
    client : int
    cam : CameraConfig
    body : int
        PyBullet id of the workpiece.
    rng : np.random.Generator
        The world's seeded stream (the same seed gives the same noise).
    t : float, s
        Time stamp of the event.
    edge_m : float, optional, m
        Edge of the cube; default read from the body's collision shape.

    Returns
    -------
    VisionEvent
        ``LOCATED`` with the estimate, or ``NOT_VISIBLE``.
    """
    if edge_m is None:
        shape = p.getCollisionShapeData(body, -1, physicsClientId=client)[0]
        # PyBullet reports a box's full extents (not the half extents it was built with)
        edge_m = float(shape[3][2]) if shape[2] == p.GEOM_BOX else 0.0
    _, depth, seg = render(client, cam)
    rows, cols = np.nonzero(seg == body)
    footprint = pixel_footprint(cam)
    if rows.size == 0:
        return VisionEvent(VisionStatus.NOT_VISIBLE, t, None, 0, cam.noise_m, footprint)
    points = unproject(cam, rows.astype(float), cols.astype(float), depth[rows, cols])
    top = points[points[:, 2] >= points[:, 2].max() - TOP_FACE_BAND_M]
    centre = top.mean(axis=0)
    centre[2] -= 0.5 * edge_m
    noisy = centre + rng.normal(0.0, cam.noise_m, 3) if cam.noise_m > 0 else centre
    return VisionEvent(VisionStatus.LOCATED, t, noisy, int(rows.size), cam.noise_m, footprint)
