"""Type stubs of :mod:`aris`."""

import os
from typing import Any, Iterable, Mapping, Optional, Sequence, Union

import gymnasium as gym
import numpy as np
import numpy.typing as npt

MODEL_VERSION: int
SCHEMES: tuple[str, ...]

Config = Union[None, str, os.PathLike[str], Mapping[str, Any]]

class ArisEnv(gym.Env[npt.NDArray[np.float32], npt.NDArray[np.float32]]):
    def __init__(
        self, config: Config = None, *, role: str = "train", base: Optional[Mapping[str, Any]] = None, **overrides: Any
    ) -> None: ...
    @property
    def config_toml(self) -> str: ...
    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict] = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]: ...
    def step(
        self, action: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any]]: ...

class VectorArisEnv(gym.vector.VectorEnv):
    num_envs: int
    def __init__(
        self,
        num_envs: int,
        config: Config = None,
        *,
        role: str = "train",
        copy: bool = True,
        base: Optional[Mapping[str, Any]] = None,
        **overrides: Any,
    ) -> None: ...
    def reset(
        self, *, seed: Union[None, int, Sequence[Optional[int]]] = None, options: Optional[dict] = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]: ...
    def step(
        self, actions: npt.ArrayLike
    ) -> tuple[
        npt.NDArray[np.float32], npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.bool_], dict[str, Any]
    ]: ...

def references(
    config: Config = None,
    *,
    seeds: Iterable[int] = ...,
    cem_iterations: Optional[int] = None,
    base: Optional[Mapping[str, Any]] = None,
    **overrides: Any,
) -> list[dict[str, Any]]: ...
