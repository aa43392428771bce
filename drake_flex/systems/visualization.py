"""Meshcat animation of the arm: links, joints and the flexible link drawn
from its mode shapes as rigid segments (design 5: recordings keep
transforms only, so a bending beam is a chain of segments moved per frame).

The arm's plane (x, y) is drawn as Meshcat's vertical X-Z plane, facing the
default camera. Meshcat is optional: nothing else in the package imports
this module.
"""

from __future__ import annotations

import logging

import numpy as np
from pydrake.geometry import Box, Meshcat, MeshcatParams, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem

LINK_COLOR = Rgba(0.2, 0.4, 0.8, 1.0)
JOINT_COLOR = Rgba(0.15, 0.15, 0.15, 1.0)
TIP_COLOR = Rgba(0.85, 0.3, 0.1, 1.0)


def _segments(points: np.ndarray) -> list[tuple[int, int]]:
    """Index pairs of consecutive points that are not coincident."""
    return [(i, i + 1) for i in range(len(points) - 1)
            if np.linalg.norm(points[i + 1] - points[i]) > 1e-9]


def _pose(a: np.ndarray, b: np.ndarray) -> RigidTransform:
    """A box's pose along the segment a -> b of the plane (x, y)."""
    d = b - a
    angle = np.arctan2(d[1], d[0])
    mid = 0.5 * (a + b)
    # plane (x, y) -> Meshcat (X, Z); the segment's axis is the box's x
    return RigidTransform(RotationMatrix.MakeYRotation(-angle),
                          [mid[0], 0.0, mid[1]])


def frame(meshcat: Meshcat, reach: float) -> None:
    """Point the camera at the hub from in front of the arm's plane, far
    enough that the disc the arm can reach (radius ``reach``, m) fills
    most of the view: Meshcat's perspective camera sees 75 degrees
    vertically, so the disc just fits at reach / tan(37.5 deg) = 1.30
    reach; 1.6 reach leaves a margin."""
    meshcat.SetCameraPose(np.array([0.0, -1.6 * reach, 0.0]), np.zeros(3))


class ArmDrawing:
    """The arm's Meshcat objects under ``prefix``: segments along
    ``model.link_points(q)``, the joints and the tip."""

    def __init__(self, meshcat: Meshcat, model,
                 prefix: str = "drake_flex") -> None:
        self.meshcat, self.model, self.prefix = meshcat, model, prefix
        points = model.link_points(np.zeros(model.n_q))
        self.pairs = _segments(points)
        scale = float(np.max(np.linalg.norm(points, axis=1)))
        width = 0.02 * scale
        for k, (i, j) in enumerate(self.pairs):
            length = float(np.linalg.norm(points[j] - points[i]))
            meshcat.SetObject(f"{prefix}/segment_{k}",
                              Box(length, width, width), LINK_COLOR)
        self.joints = list(range(model.n_u))
        for k in self.joints:
            meshcat.SetObject(f"{prefix}/joint_{k}", Sphere(1.5 * width),
                              JOINT_COLOR)
        meshcat.SetObject(f"{prefix}/tip", Sphere(1.2 * width), TIP_COLOR)
        frame(meshcat, scale)

    def draw(self, q: np.ndarray, t: float) -> None:
        """The arm at configuration ``q``, at time ``t`` of a recording."""
        points = self.model.link_points(q)
        prefix, meshcat = self.prefix, self.meshcat
        for k, (i, j) in enumerate(self.pairs):
            meshcat.SetTransform(f"{prefix}/segment_{k}",
                                 _pose(points[i], points[j]), t)
        corners = self.model.joint_positions(q)
        for k, p in zip(self.joints, corners, strict=True):
            meshcat.SetTransform(f"{prefix}/joint_{k}",
                                 RigidTransform([p[0], 0.0, p[1]]), t)
        tip = points[-1]
        meshcat.SetTransform(f"{prefix}/tip",
                             RigidTransform([tip[0], 0.0, tip[1]]), t)


class ArmVisualizer(LeafSystem):
    """Draws ``model.link_points(q)`` in Meshcat at ``fps`` frames per
    second (input port ``state``). With a recording started on the Meshcat
    instance, every frame is also recorded at the simulation time."""

    def __init__(self, meshcat: Meshcat, model, fps: float = 30.0,
                 prefix: str = "drake_flex") -> None:
        super().__init__()
        self.model = model
        self.drawing = ArmDrawing(meshcat, model, prefix)
        self.DeclareVectorInputPort("state", 2 * model.n_q)
        self.DeclarePeriodicPublishEvent(1.0 / fps, 0.0, self._draw)
        self.DeclareForcedPublishEvent(self._draw)

    def _draw(self, context):
        x = self.get_input_port(0).Eval(context)
        self.drawing.draw(x[: self.model.n_q], context.get_time())


def record(meshcat: Meshcat, model, times: np.ndarray, states: np.ndarray,
           fps: float = 30.0, prefix: str = "drake_flex") -> None:
    """Meshcat's recording of a finished run, from its logged plant states
    (``states[2 n_q, k]`` at ``times``), ``fps`` frames per second,
    published (``meshcat.StaticHtml()`` then saves it)."""
    drawing = ArmDrawing(meshcat, model, prefix)
    meshcat.StartRecording(frames_per_second=fps,
                           set_visualizations_while_recording=False)
    frames = np.arange(times[0], times[-1] + 0.5 / fps, 1.0 / fps)
    frames = frames[frames <= times[-1]]
    n_q = model.n_q
    for t in frames:
        q = np.array([np.interp(t, times, states[i]) for i in range(n_q)])
        drawing.draw(q, float(t))
    meshcat.StopRecording()
    drawing.draw(states[:n_q, 0], float(times[0]))  # the scene: at rest
    meshcat.PublishRecording()


RESOLVE_SECONDS = 5.0  # the longest a host name's lookup may take


def listenable(host: str) -> None:
    """RuntimeError unless a server can listen on ``host`` here: a name
    that resolves (within RESOLVE_SECONDS) to an address of this machine,
    or "*" (every interface). Drake's Meshcat retries such a host for
    minutes, deaf to Ctrl-C, before it gives up."""
    import socket
    import threading

    if host == "*":
        return
    shown = repr(host[:60])
    found: list = []

    def lookup() -> None:
        try:
            found.append(socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM))
        except (OSError, UnicodeError, ValueError) as err:
            found.append(err)

    # a daemon thread: a lookup that hangs neither holds the process's exit
    # nor Ctrl-C, which the main thread keeps receiving while it waits
    worker = threading.Thread(target=lookup, daemon=True)
    worker.start()
    worker.join(RESOLVE_SECONDS)
    if not found:
        raise RuntimeError(f"host {shown} did not resolve within "
                           f"{RESOLVE_SECONDS:g} s")
    addresses = found[0]
    if isinstance(addresses, Exception):
        raise RuntimeError(f"host {shown} does not resolve "
                           f"({str(addresses)[:60]})")
    for family, kind, proto, _, address in addresses:
        try:
            with socket.socket(family, kind, proto) as probe:
                probe.bind((address[0], 0, *address[2:]))
            return
        except OSError:
            continue
    raise RuntimeError(f"host {shown} is not an address of this machine: "
                       "use localhost, 0.0.0.0 or one of its own")


def start_meshcat(host: str = "localhost", quiet: bool = False) -> Meshcat:
    """A Meshcat server (ports 7000-7099) listening on ``host`` only:
    localhost by default (Drake's own default, ``*``, answers on every
    interface); "0.0.0.0" opens it deliberately (a container). ``quiet``
    drops Drake's "listening for connections" line (a run that only saves
    a recording has no viewer to connect). Raises RuntimeError where the
    network policy forbids one (``DRAKE_ALLOW_NETWORK``), or where
    ``host`` is not an address of this machine (``listenable``)."""
    listenable(host)
    params = MeshcatParams()
    params.host = host
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    if quiet:
        drake_log.setLevel(logging.WARNING)
    try:
        return Meshcat(params)
    finally:
        drake_log.setLevel(level)
