"""Pictures of MuJoCo tasks: ``infomotiv render hexapod-rescue --wall-height 0.2 --out x.png``.

:func:`render_task` draws a task's ``model`` after it has settled for a moment
under the zero controller, or the episode of a controller ``theta`` (a picture
of its last state, or an animated GIF with ``out="*.gif"``). It renders
offscreen with ``mujoco.Renderer``; the OpenGL backend is fixed when
``mujoco`` is imported (environment variable ``MUJOCO_GL``) and a failed GLFW
start can abort the process, so each backend is tried in a child process:
``MUJOCO_GL`` if set (else ``glfw`` if there is a ``DISPLAY``), then ``egl``
(GPU or Mesa's EGL) and ``osmesa`` (software). Where no OpenGL works, it falls
back to a schematic top and side view drawn with matplotlib from the model's
geom positions, and says so (``method`` and ``reason`` of the returned dict;
the CLI prints them). It never crashes for lack of a display.
"""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_write

__all__ = ["render_task", "write_png"]

_BACKENDS = ("egl", "osmesa")


def write_png(path: str | Path, rgb: np.ndarray) -> None:
    """Write an (h, w, 3) uint8 image as PNG, atomically (temp file + os.replace)."""
    img = np.ascontiguousarray(rgb, dtype=np.uint8)
    if img.ndim != 3 or img.shape[2] != 3:
        raise ValueError(f"rgb must have shape (height, width, 3), got {img.shape}")
    h, w, _ = img.shape
    raw = b"".join(b"\x00" + img[i].tobytes() for i in range(h))  # filter 0 per row

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data))
            + kind
            + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
        )

    png = (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw, 6))
        + chunk(b"IEND", b"")
    )
    atomic_write(path, lambda f: f.write(png))


def _steps(task: Any, theta: np.ndarray | None) -> int:
    """Control steps to show: 1 s of the zero controller, or theta's whole episode."""
    return int(round(1.0 / task.control_dt)) if theta is None else task.horizon


def _states(task: Any, theta: np.ndarray | None):
    """MjData after each shown control step (the same object, advanced in place)."""
    zeros = np.zeros(task.n_params)
    n = _steps(task, theta)
    for i, d in enumerate(task.rollout(zeros if theta is None else theta)):
        yield i, d
        if i + 1 >= n:
            return


def _final_state(task: Any, theta: np.ndarray | None):
    d = None
    for _, d in _states(task, theta):  # noqa: B007 - the last state is the result
        pass
    return d


def _camera(task: Any, d: Any):
    import mujoco

    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    torso = task.model.geom("torso").id
    extent = float(np.linalg.norm(task.model.geom_size[torso]))  # the floor spoils stat.extent
    trap = getattr(task, "trap_radius", None)
    cam.lookat[:] = d.xpos[task._torso]
    cam.lookat[2] = 0.2
    cam.distance = 2.6 * trap if trap else 4.0 * extent
    cam.azimuth = 135.0
    cam.elevation = -30.0
    return cam


def _write_gif(path: Path, frames: list[np.ndarray], fps: float) -> None:
    try:
        from PIL import Image
    except ImportError as exc:  # pragma: no cover - pillow comes with matplotlib
        raise RuntimeError("an animated GIF needs pillow (pip install pillow)") from exc
    images = [Image.fromarray(f) for f in frames]
    atomic_write(
        path,
        lambda f: images[0].save(
            f,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=int(1000 / fps),
            loop=0,
        ),
    )


def _render_here(spec: dict) -> None:
    """Render in this process with its MUJOCO_GL backend; raises on failure."""
    import mujoco

    from . import get

    task = get(spec["name"], **spec["params"])
    theta = None if spec["theta"] is None else np.asarray(spec["theta"], dtype=np.float64)
    out = Path(spec["out"])
    gif = out.suffix.lower() == ".gif"
    # a GIF shows about 100 frames of the episode, the camera following the torso
    n = _steps(task, theta)
    stride = max(1, n // 100)
    frames = []
    with mujoco.Renderer(task.model, spec["height"], spec["width"]) as renderer:
        for i, d in _states(task, theta):
            if i == n - 1 or (gif and i % stride == 0):
                renderer.update_scene(d, camera=_camera(task, d))
                frames.append(renderer.render())
    if gif:
        _write_gif(out, frames, fps=1.0 / (stride * task.control_dt))
    else:
        write_png(out, frames[-1])


def _worker() -> None:  # entry of the child process
    _render_here(json.loads(sys.argv[1]))


def _render_child(backend: str, spec: dict) -> str | None:
    """Render in a child process with MUJOCO_GL=backend; None on success, else why not."""
    env = {**os.environ, "MUJOCO_GL": backend}
    if backend == "egl":
        env.setdefault("PYOPENGL_PLATFORM", "egl")
    elif backend == "osmesa":
        env.setdefault("PYOPENGL_PLATFORM", "osmesa")
    code = "from infomotiv.tasks.render import _worker; _worker()"
    try:
        proc = subprocess.run(
            [sys.executable, "-c", code, json.dumps(spec)],
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"{backend}: {exc}"
    if proc.returncode == 0 and Path(spec["out"]).exists():
        return None
    lines = (proc.stderr or proc.stdout or "").strip().splitlines()
    return f"{backend}: {lines[-1] if lines else f'exit status {proc.returncode}'}"


def _schematic(
    task: Any, theta: np.ndarray | None, out: Path, width: int, height: int, reason: str
) -> None:
    """Top and side view of the shown state's geoms (matplotlib, Agg)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import mujoco
    from matplotlib.patches import Rectangle

    m = task.model
    d = _final_state(task, theta)
    fig, axes = plt.subplots(1, 2, figsize=(width / 100, height / 100), dpi=100)
    for ax, (i, j), title in zip(
        axes, ((0, 1), (0, 2)), ("top view (x, y)", "side view (x, z)"), strict=True
    ):
        for g in range(m.ngeom):
            kind = m.geom_type[g]
            if kind == mujoco.mjtGeom.mjGEOM_PLANE or m.geom_group[g] >= 3:
                continue
            pos, mat, size = d.geom_xpos[g], d.geom_xmat[g].reshape(3, 3), m.geom_size[g]
            if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                a, b = pos + mat[:, 2] * size[1], pos - mat[:, 2] * size[1]
                ax.plot([a[i], b[i]], [a[j], b[j]], lw=max(1.0, 300 * size[0] / 4), color="C0")
            elif kind == mujoco.mjtGeom.mjGEOM_BOX:
                # axis-aligned extent of the (possibly rotated) box
                half = np.abs(mat) @ size
                name = m.geom(g).name
                color = "C3" if name.startswith("wall") else "C1"
                ax.add_patch(
                    Rectangle(
                        (pos[i] - half[i], pos[j] - half[j]),
                        2 * half[i],
                        2 * half[j],
                        color=color,
                        alpha=0.6,
                    )
                )
        if j == 2:
            ax.axhline(0.0, color="k", lw=0.8)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_title(title, fontsize=9)
    fig.suptitle(f"{task!r}\nschematic fallback: {reason}", fontsize=7)
    fig.tight_layout()
    try:
        atomic_write(out, lambda f: fig.savefig(f, format="png"))
    finally:
        plt.close(fig)


def render_task(
    name: str,
    out: str | Path,
    *,
    theta: Any = None,
    width: int = 640,
    height: int = 480,
    backend: str | None = None,
    **params: Any,
) -> dict[str, Any]:
    """Render task ``name`` (made with ``params``) to ``out`` (.png, or .gif: a video).

    Parameters
    ----------
    name : str
        A registered task with a ``model`` (``"hexapod-rescue"``, ...).
    out : path
        Written atomically. ``.png``: one picture; ``.gif``: an animated GIF of
        the shown steps (about 100 frames, the camera following the torso;
        needs OpenGL and pillow).
    theta : array_like, optional
        A controller: show its whole episode (the picture: its last state).
        Default: the robot after 1 s of the zero controller (standing).
    width, height : int
        Image size in pixels.
    backend : {"auto", "mujoco", "schematic"}, optional
        "auto" (default): offscreen MuJoCo, trying the process's MUJOCO_GL then
        egl and osmesa in child processes, else the schematic; "mujoco": fail
        if no OpenGL works; "schematic": the matplotlib drawing only.

    Returns
    -------
    dict with ``out``, ``method`` ("mujoco" or "schematic") and ``reason``
    (why OpenGL rendering was not used, or None).
    """
    from .._validation import check_choice, check_int
    from . import get

    width = check_int(width, "width", minimum=16)
    height = check_int(height, "height", minimum=16)
    backend = check_choice(backend or "auto", "backend", ("auto", "mujoco", "schematic"))
    out = Path(out)
    suffix = check_choice(out.suffix.lower(), "out's suffix", (".png", ".gif"))
    task = get(name, **params)  # validates name and params before any rendering
    if not hasattr(task, "model"):
        raise ValueError(f"task {name!r} has no MuJoCo model to render")
    theta_arr = None if theta is None else task.check_theta(theta)
    spec = {
        "name": name,
        "params": params,
        "out": str(out),
        "width": width,
        "height": height,
        "theta": None if theta_arr is None else theta_arr.tolist(),
    }
    reasons: list[str] = []
    if backend != "schematic":
        # Each try runs in a child process: the backend is fixed at import of
        # mujoco, and a failed GLFW start can abort the whole process.
        current = os.environ.get("MUJOCO_GL", "").lower()
        tries = [current] if current else (["glfw"] if os.environ.get("DISPLAY") else [])
        tries += [b for b in _BACKENDS if b not in tries]
        for b in tries:
            why = _render_child(b, spec)
            if why is None:
                return {"out": str(out), "method": "mujoco", "reason": None, "backend": b}
            reasons.append(why)
        if backend == "mujoco" or suffix == ".gif":
            raise RuntimeError("no OpenGL backend could render: " + "; ".join(reasons))
    elif suffix == ".gif":
        raise ValueError("an animated GIF needs backend 'auto' or 'mujoco', not 'schematic'")
    reason = "; ".join(reasons) if reasons else "schematic requested"
    _schematic(task, theta_arr, out, width, height, "no OpenGL" if reasons else reason)
    return {"out": str(out), "method": "schematic", "reason": reason}
