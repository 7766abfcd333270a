"""Type stubs of the extension module ``aris._aris`` (the Rust side of :mod:`aris`)."""

from typing import Any, Optional, Sequence

import numpy as np
import numpy.typing as npt

MODEL_VERSION: int

class Env:
    """One aerial-RIS environment; observations are written into the caller's buffer."""

    def __init__(
        self,
        config_path: Optional[str] = None,
        overrides: Sequence[tuple[str, str]] = ...,
        allow_unphysical: bool = False,
        role: str = "train",
    ) -> None: ...
    @property
    def observation_dim(self) -> int: ...
    @property
    def action_dim(self) -> int: ...
    @property
    def episode_slots(self) -> int: ...
    def observation_bounds(self) -> tuple[list[float], list[float]]: ...
    def observation_names(self) -> list[str]: ...
    def config_toml(self) -> str: ...
    def reset(self, obs: npt.NDArray[np.float32], seed: Optional[int] = None) -> dict[str, Any]: ...
    def step(
        self, action: npt.NDArray[np.float32], obs: npt.NDArray[np.float32]
    ) -> tuple[float, bool, bool, dict[str, Any]]: ...

class VectorEnv:
    """``n`` environments stepped in one call with the GIL released (next-step autoreset)."""

    def __init__(
        self,
        n: int,
        config_path: Optional[str] = None,
        overrides: Sequence[tuple[str, str]] = ...,
        allow_unphysical: bool = False,
        role: str = "train",
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def observation_dim(self) -> int: ...
    @property
    def action_dim(self) -> int: ...
    def observation_bounds(self) -> tuple[list[float], list[float]]: ...
    def observation_names(self) -> list[str]: ...
    def reset(
        self, obs: npt.NDArray[np.float32], seed: Optional[int] = None, seeds: Optional[list[Optional[int]]] = None
    ) -> None: ...
    def step(
        self,
        actions: npt.NDArray[np.float32],
        obs: npt.NDArray[np.float32],
        rewards: npt.NDArray[np.float64],
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
        sum_rates: npt.NDArray[np.float64],
    ) -> None: ...

def references(
    seeds: Sequence[int],
    config_path: Optional[str] = None,
    overrides: Sequence[tuple[str, str]] = ...,
    allow_unphysical: bool = False,
    cem_iterations: Optional[int] = None,
) -> list[dict[str, Any]]: ...
