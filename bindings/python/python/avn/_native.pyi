"""Type stubs of avn's compiled module (bindings/python/src/core.rs)."""

from typing import Any, Optional

import numpy as np
import numpy.typing as npt

__version__: str

class Core:
    """N environments of one task, stepped in Rust with the GIL released."""

    def __init__(
        self,
        kind: str,
        num_envs: int,
        preset: str,
        scenes: str,
        sounds: str,
        seed: int,
        depth: bool,
        depth_size: int,
        extra_view: bool,
        pointgoal: bool,
        max_steps: int,
        episodes_per_scene: int,
        rir_cache_mb: int,
        autoreset: bool,
    ) -> None: ...
    @property
    def fields(self) -> list[tuple[str, list[int], float]]:
        """`(name, shape, low)` of each observation key, without the batch axis."""
    @property
    def num_actions(self) -> int: ...
    @property
    def num_envs(self) -> int: ...
    def reset(
        self, seeds: Optional[list[int]] = None
    ) -> tuple[dict[str, npt.NDArray[np.float32]], dict[str, np.ndarray]]: ...
    def step(
        self, actions: npt.NDArray[np.int64]
    ) -> tuple[
        dict[str, npt.NDArray[np.float32]],
        npt.NDArray[np.float32],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        dict[str, np.ndarray],
    ]: ...
    def episodes(self) -> list[Optional[dict[str, Any]]]: ...
