"""Animated GIFs of rendered frames (Pillow, which matplotlib already depends on)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from fovgym.core.atomic_files import atomic_write


def write_gif(frames: Sequence[np.ndarray], path: str | Path, fps: float, every: int = 1) -> Path:
    """Write ``frames`` (uint8 (H, W, 3) arrays, all one size) to ``path`` as a looping GIF.

    Args:
        frames: the frames in order.
        path: the output file; written to a temporary name first, then moved into place.
        fps: frames per second of ``frames`` (the env's ``render_fps``).
        every: keep every ``every``-th frame (and the last); each kept frame is shown
            for ``every / fps`` s, so the GIF still plays in real time.

    Raises:
        ValueError: no frames, frames of different sizes or not uint8 RGB, fps <= 0, every < 1.
    """
    from PIL import Image

    if not frames:
        raise ValueError("frames: expected at least one frame, got none")
    if not fps > 0 or every < 1:
        raise ValueError(f"fps must be > 0 and every >= 1, got fps={fps}, every={every}")
    shape = frames[0].shape
    for i, frame in enumerate(frames):
        if frame.shape != shape or frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
            raise ValueError(f"frames[{i}]: expected uint8 {shape} RGB like frames[0], got "
                             f"{frame.dtype} {frame.shape}")
    kept = list(frames[::every])
    if (len(frames) - 1) % every:
        kept.append(frames[-1])
    images = [Image.fromarray(f) for f in kept]
    return atomic_write(path, lambda fh: images[0].save(
        fh, format="GIF", save_all=True, append_images=images[1:], duration=int(round(1000 * every / fps)),
        loop=0, optimize=False))
