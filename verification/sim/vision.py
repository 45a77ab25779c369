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

import numpy as np
import pybullet as p

from verification.sim.config import CameraConfig

TOP_FACE_BAND_M = 0.005


@dataclass(frozen=True, eq=False)
class VisionEvent:
    """The "workpiece located" event of SPEC §3 (a token for P1).

    Attributes
    ----------
    status : str
        ``"located"`` or ``"not_visible"``.
    t : float, s
    position : np.ndarray or None, shape (3,), m
        Estimated centre of the workpiece (world), noise included.
    n_pixels : int
        Workpiece pixels in the segmentation mask.
    noise_m : float, m
        The standard deviation of the added noise.
    pixel_footprint_m : float, m
        Width of one pixel at the target plane.
    """

    status: str
    t: float
    position: np.ndarray | None
    n_pixels: int
    noise_m: float
    pixel_footprint_m: float


def camera_matrices(cam: CameraConfig) -> tuple[list[float], list[float]]:
    """PyBullet view and projection matrices (column-major lists of 16)."""
    view = p.computeViewMatrix(list(cam.eye), list(cam.target), list(cam.up))
    proj = p.computeProjectionMatrixFOV(cam.fov_deg, cam.width_px / cam.height_px,
                                        cam.near_m, cam.far_m)
    return view, proj


def pixel_footprint(cam: CameraConfig) -> float:
    """Width (m) of one pixel at the distance of ``cam.target``."""
    distance = float(np.linalg.norm(np.subtract(cam.target, cam.eye)))
    return 2.0 * distance * np.tan(np.radians(cam.fov_deg) / 2.0) / cam.height_px


def render(client: int, cam: CameraConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RGB (h, w, 4) uint8, depth buffer (h, w) in [0, 1] and segmentation (h, w) int."""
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
    """World points (k, 3), m, of pixels (row, col) with depth-buffer values in [0, 1]."""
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
    """
    if edge_m is None:
        shape = p.getCollisionShapeData(body, -1, physicsClientId=client)[0]
        # PyBullet reports a box's full extents (not the half extents it was built with)
        edge_m = float(shape[3][2]) if shape[2] == p.GEOM_BOX else 0.0
    _, depth, seg = render(client, cam)
    rows, cols = np.nonzero(seg == body)
    footprint = pixel_footprint(cam)
    if rows.size == 0:
        return VisionEvent("not_visible", t, None, 0, cam.noise_m, footprint)
    points = unproject(cam, rows.astype(float), cols.astype(float), depth[rows, cols])
    top = points[points[:, 2] >= points[:, 2].max() - TOP_FACE_BAND_M]
    centre = top.mean(axis=0)
    centre[2] -= 0.5 * edge_m
    noisy = centre + rng.normal(0.0, cam.noise_m, 3) if cam.noise_m > 0 else centre
    return VisionEvent("located", t, noisy, int(rows.size), cam.noise_m, footprint)
