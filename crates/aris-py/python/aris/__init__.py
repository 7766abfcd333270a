"""aris: the aerial-RIS environment of the aris workspace as a Gymnasium package.

A quadrotor UAV carries a reconfigurable intelligent surface (RIS) that reflects a
multi-antenna base station's signal to ground users. The physics (Euler-angle flight,
rotor energy, tilt-dependent RIS gain, Rician channels, zero forcing with water-filling) and
the MDP run in Rust; this package gives them Gymnasium's interfaces:

- :class:`ArisEnv`: a ``gymnasium.Env`` (``gymnasium.make("aris/Paper-v0")``).
- :class:`VectorArisEnv`: a ``gymnasium.vector.VectorEnv`` stepping ``n`` environments in
  Rust in one call, with the GIL released.
- :func:`references`: the non-learning references (hover, go-to-best, planned) on the same
  scenario and fading seeds, as ``cargo xtask references`` computes them.

A configuration is ``None`` (the paper's defaults), a path to a TOML file (an environment
file such as ``configs/paper.toml``, or a run configuration such as ``configs/aris.toml``,
whose ``[env]`` section is taken), or a dict with the keys of ``cargo xtask train --set``
(``{"scenario.n_elements": 80, "scheme.name": "no-tilt"}``). Keyword overrides use ``__``
for the dot (``ArisEnv(scenario__n_elements=80)``). A bad key or value raises ``ValueError``
naming the field and the value, as the command line does.
"""

from __future__ import annotations

import json
import numbers
import os
from typing import Any, Iterable, Mapping, Optional, Sequence, Union

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from ._aris import MODEL_VERSION, Env as _Env, VectorEnv as _VectorEnv, references as _references

__all__ = ["ArisEnv", "VectorArisEnv", "references", "MODEL_VERSION", "SCHEMES", "PHASE_DESIGNS"]

Config = Union[None, str, "os.PathLike[str]", Mapping[str, Any]]

#: The schemes of the paper, by the name ``scheme.name`` takes. The phase design is the
#: other axis, ``mdp.phases``: one of :data:`PHASE_DESIGNS`.
SCHEMES = ("proposed", "no-tilt", "ignore-tilt", "fixed")

#: The phase designs, by the name ``mdp.phases`` takes: ``learned`` (the paper's MDP), ``fixed``
#: (all π), ``random`` (the random-phase baseline), ``optimized`` (searched per slot).
PHASE_DESIGNS = ("learned", "fixed", "random", "optimized")


def _toml_value(v: Any) -> str:
    """A Python value (NumPy scalars included) as the TOML text ``--set`` takes."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        return repr(float(v))
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise ValueError(f"`{v!r}` is not a configuration value (number, bool, string or list)")


_SEED_MAX = 2**64 - 1


def _seed(seed: Any, what: str = "seed") -> Optional[int]:
    """A fading seed as an int in [0, 2^64 - 1], or None; else a ValueError naming it."""
    if seed is None:
        return None
    if isinstance(seed, np.ndarray) and seed.ndim == 0:
        seed = seed.item()
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral):
        raise ValueError(f"`{what}` ({seed!r}) must be an integer in [0, 2^64 - 1] or None")
    s = int(seed)
    if not 0 <= s <= _SEED_MAX:
        raise ValueError(f"`{what}` ({s}) must lie in [0, 2^64 - 1]")
    return s


def _split(
    config: Config, overrides: Mapping[str, Any], base: Optional[Mapping[str, Any]] = None
) -> tuple[Optional[str], list[tuple[str, str]], bool]:
    """(TOML path or None, the (dotted key, TOML value) overrides, allow_unphysical): a
    registered id's ``base`` settings first, then a ``config`` dict, then the keywords."""
    path: Optional[str] = None
    pairs: list[tuple[str, str]] = [(str(k), _toml_value(v)) for k, v in (base or {}).items()]
    allow = False
    if config is None:
        pass
    elif isinstance(config, (str, os.PathLike)):
        path = os.fspath(config)
    elif isinstance(config, Mapping):
        for k, v in config.items():
            if k in ("allow_unphysical", "run.allow_unphysical"):
                allow = bool(v)
            else:
                pairs.append((str(k), _toml_value(v)))
    else:
        raise ValueError(f"`config` ({config!r}) must be None, a TOML path or a dict of --set keys")
    for k, v in overrides.items():
        if k == "allow_unphysical":
            allow = bool(v)
        else:
            pairs.append((k.replace("__", "."), _toml_value(v)))
    return path, pairs, allow


class ArisEnv(gym.Env[npt.NDArray[np.float32], npt.NDArray[np.float32]]):
    """One aerial-RIS environment (the MDP of docs/model.md section 8).

    Observation: ``Box`` of float32, 11 entries per ARIS (attitude, position, velocity,
    cumulative sum-rate, energy, slot). Action: ``Box`` of float32 in [-1, 1]: per ARIS the
    attitude change, then the phases where the scheme and ``mdp.phases`` put them in the
    action. ``info`` carries the step's sum-rate, per-user rates, energy, penalty terms and
    violations. ``role="evaluate"`` gives the evaluation physics (differs for ``ignore-tilt``).
    ``base`` holds a registered id's own settings (``--set`` keys); ``config`` and the keyword
    overrides apply over them, a TOML file under them.
    """

    metadata = {"render_modes": []}

    def __init__(
        self, config: Config = None, *, role: str = "train", base: Optional[Mapping[str, Any]] = None, **overrides: Any
    ) -> None:
        super().__init__()
        path, pairs, allow = _split(config, overrides, base)
        self._env = _Env(path, pairs, allow, role)
        low, high = self._env.observation_bounds()
        self.observation_space = spaces.Box(
            low=np.asarray(low, dtype=np.float32), high=np.asarray(high, dtype=np.float32), dtype=np.float32
        )
        self.action_space = spaces.Box(low=-1.0, high=1.0, shape=(self._env.action_dim,), dtype=np.float32)
        #: The observation's entry names, in order (``sin_yaw``, ``cos_yaw``, ``roll``, ...), the
        #: layout the Rust crate defines once (``aris_env::ObsEntry``).
        self.observation_names: list[str] = self._env.observation_names()
        self._obs = np.zeros(self._env.observation_dim, dtype=np.float32)
        self._seeded = False

    @property
    def config_toml(self) -> str:
        """The resolved environment configuration as TOML."""
        return self._env.config_toml()

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict] = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
        seed = _seed(seed)
        super().reset(seed=seed)
        # With a seed, the episode's fading restarts from it (as in the Rust env). Without one,
        # the first reset draws it from `np_random` (OS entropy, as Gymnasium does: n copies
        # made by SyncVectorEnv or SB3's make_vec_env then differ); later ones continue the
        # environment's own stream.
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63))
        self._seeded = True
        info = self._env.reset(self._obs, seed)
        return self._obs.copy(), info

    def step(self, action: npt.ArrayLike) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        a = np.ascontiguousarray(action, dtype=np.float32).reshape(-1)
        reward, terminated, truncated, info = self._env.step(a, self._obs)
        return self._obs.copy(), float(reward), bool(terminated), bool(truncated), info


class VectorArisEnv(gym.vector.VectorEnv):
    """``n`` aerial-RIS environments stepped in Rust in one call (the GIL released).

    Autoreset follows Gymnasium 1.x's next-step mode: after an episode ends, the next
    ``step`` resets that environment and reports its first observation with reward 0.
    ``reset(seed=s)`` seeds environment i with fading seed ``s + i``; ``reset(seed=[s0, s1,
    ...])`` gives each its own (``None``: it continues its stream), as Gymnasium's vector
    environments take them. ``infos`` carries each
    environment's step sum-rate (with Gymnasium's ``_sum_rate`` mask, all true). The first
    reset without a seed takes one from OS entropy (environment i: that + i), as Gymnasium
    does. With ``copy=False`` the observation array returned is the
    preallocated buffer itself (overwritten by the next call).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        config: Config = None,
        *,
        role: str = "train",
        copy: bool = True,
        base: Optional[Mapping[str, Any]] = None,
        **overrides: Any,
    ) -> None:
        path, pairs, allow = _split(config, overrides, base)
        self._env = _VectorEnv(int(num_envs), path, pairs, allow, role)
        self.num_envs = self._env.num_envs
        low, high = self._env.observation_bounds()
        self.single_observation_space = spaces.Box(
            low=np.asarray(low, dtype=np.float32), high=np.asarray(high, dtype=np.float32), dtype=np.float32
        )
        self.single_action_space = spaces.Box(low=-1.0, high=1.0, shape=(self._env.action_dim,), dtype=np.float32)
        #: One environment's observation entry names, in order.
        self.observation_names: list[str] = self._env.observation_names()
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        n, od = self.num_envs, self._env.observation_dim
        self._obs = np.zeros((n, od), dtype=np.float32)
        self._rewards = np.zeros(n, dtype=np.float64)
        self._terminated = np.zeros(n, dtype=np.bool_)
        self._truncated = np.zeros(n, dtype=np.bool_)
        self._sum_rates = np.zeros(n, dtype=np.float64)
        self._copy = copy
        self._seeded = False

    def _out(self, a: np.ndarray) -> np.ndarray:
        return a.copy() if self._copy else a

    def reset(
        self, *, seed: Union[None, int, Sequence[Optional[int]]] = None, options: Optional[dict] = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
        if seed is None and not self._seeded:
            # As ArisEnv: the first reset without a seed takes one from OS entropy.
            seed = int(np.random.default_rng().integers(0, 2**63))
        self._seeded = True
        if seed is None or not isinstance(seed, (list, tuple, range, np.ndarray)) or np.ndim(seed) == 0:
            self._env.reset(self._obs, _seed(seed))
        else:
            self._env.reset(self._obs, None, [_seed(s, f"seed[{i}]") for i, s in enumerate(seed)])
        return self._out(self._obs), {}

    def step(
        self, actions: npt.ArrayLike
    ) -> tuple[
        npt.NDArray[np.float32], npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.bool_], dict[str, Any]
    ]:
        a = np.ascontiguousarray(actions, dtype=np.float32)
        if a.shape != self.action_space.shape:
            raise ValueError(
                f"the actions array has shape {a.shape}; the environments take {self.action_space.shape} "
                "(one row per environment)"
            )
        self._env.step(a, self._obs, self._rewards, self._terminated, self._truncated, self._sum_rates)
        infos = {"sum_rate": self._sum_rates.copy(), "_sum_rate": np.ones(self.num_envs, dtype=np.bool_)}
        return (
            self._out(self._obs),
            self._rewards.copy(),
            self._terminated.copy(),
            self._truncated.copy(),
            infos,
        )


def references(
    config: Config = None,
    *,
    seeds: Iterable[int] = range(1, 11),
    cem_iterations: Optional[int] = None,
    base: Optional[Mapping[str, Any]] = None,
    **overrides: Any,
) -> list[dict[str, Any]]:
    """The non-learning references on the evaluation physics of a configuration and the
    fading ``seeds`` (default 1..10, those of ``cargo xtask references``): hover, hover +
    phase-optimized, go-to-best (optimized and fixed phases), planned (optimized and fixed
    phases). One dict per reference with ``id``, ``name``, ``episodes``, ``mean_sum_rate``,
    ``std_sum_rate``, ``mean_return``, ``mean_energy_j``, ``mean_violations``, ``seconds``.
    A registered id's configuration: ``references(**gymnasium.spec(id).kwargs, seeds=...)``.
    """
    path, pairs, allow = _split(config, overrides, base)
    return _references([_seed(s, "seeds[]") for s in seeds], path, pairs, allow, cem_iterations)


def _register() -> None:
    """``aris/Paper-v0`` (the paper's MDP) and one id per scheme on it, plus
    ``aris/Recipe-v0`` (the environment of the aris recipe, configs/aris.toml). Each has
    :class:`VectorArisEnv` as its vector entry point: ``gymnasium.make_vec(id, n)`` steps the
    n environments in Rust unless ``vectorization_mode="sync"`` or ``"async"`` is asked."""
    names = {
        "proposed": "Paper",
        "no-tilt": "NoTilt",
        "ignore-tilt": "IgnoreTilt",
        "fixed": "Fixed",
    }
    for scheme, name in names.items():
        kwargs = {} if scheme == "proposed" else {"base": {"scheme.name": scheme}}
        gym.register(
            id=f"aris/{name}-v0", entry_point="aris:ArisEnv", vector_entry_point="aris:VectorArisEnv", kwargs=kwargs
        )
    # The paper's random-phase baseline: the proposed scheme under the `random` phase design.
    gym.register(
        id="aris/RandomPhase-v0",
        entry_point="aris:ArisEnv",
        vector_entry_point="aris:VectorArisEnv",
        kwargs={"base": {"mdp.phases": "random"}},
    )
    gym.register(
        id="aris/Recipe-v0",
        entry_point="aris:ArisEnv",
        vector_entry_point="aris:VectorArisEnv",
        kwargs={
            "base": {
                "uav.max_roll_rad": 0.33,
                "uav.max_pitch_rad": 0.33,
                "mdp.phases": "fixed",
                "mdp.action_layer": "safe",
                "mdp.keep_region": False,
                "mdp.energy_guard": True,
                "reward.penalty_region": 20.0,
                "reward.penalty_region_per_rate": 2.0,
            }
        },
    )


_register()
