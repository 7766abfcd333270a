"""The Python package against Gymnasium's checker and against the Rust side, bit for bit."""

import json
import os
import pathlib
import subprocess

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import aris

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[2]


def test_check_env_passes():
    env = aris.ArisEnv()
    check_env(env, skip_render_check=True)
    check_env(gym.make("aris/Paper-v0").unwrapped, skip_render_check=True)


def test_observation_names_and_finite_bounds_come_from_the_rust_layout():
    env = aris.ArisEnv()
    names = env.observation_names
    assert names[:4] == ["sin_yaw", "cos_yaw", "roll", "pitch"] and len(names) == env.observation_space.shape[0]
    low, high = env.observation_space.low, env.observation_space.high
    assert np.all(np.isfinite(low))
    # Only the cumulative sum-rate has no finite maximum (Rician fading is unbounded).
    assert [n for n, h in zip(names, high) if not np.isfinite(h)] == ["cumulative_sum_rate"]
    assert aris.VectorArisEnv(2).observation_names == names


def test_spaces_and_dtypes():
    env = gym.make("aris/Paper-v0")
    assert env.observation_space.shape == (11,) and env.observation_space.dtype == np.float32
    assert env.action_space.shape == (7,) and env.action_space.dtype == np.float32
    assert np.all(env.action_space.low == -1.0) and np.all(env.action_space.high == 1.0)
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and obs.shape == (11,)
    assert env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert isinstance(reward, float) and not terminated and not truncated
    for key in ("sum_rate", "rates", "energy_used_j", "penalty_region", "penalty_speed",
                "penalty_accel", "penalty_energy", "penalty_separation", "violations"):
        assert key in info, key
    assert len(info["rates"]) == 8 and info["sum_rate"] == pytest.approx(sum(info["rates"]))
    # The fixed RIS has only phases to act; random-phase only attitude; two ARIS double both.
    assert gym.make("aris/Fixed-v0").action_space.shape == (4,)
    assert gym.make("aris/RandomPhase-v0").action_space.shape == (3,)
    two = aris.ArisEnv({"scheme.n_aris": 2})
    assert two.observation_space.shape == (22,) and two.action_space.shape == (14,)


def test_an_episode_is_sixty_slots_and_seeding_is_deterministic():
    env = aris.ArisEnv()
    actions = [env.action_space.sample() for _ in range(60)]

    def run(seed):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for t, a in enumerate(actions):
            obs, r, term, trunc, info = env.step(a)
            out.append(obs)
            assert trunc == (t == 59) and not term
            assert env.observation_space.contains(obs), (t, obs)
        return np.array(out)

    a, b, c = run(5), run(5), run(6)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_the_rust_episode_is_replayed_bit_for_bit():
    """The rewards of `crates/aris-env/tests/python_episode.rs`'s episode, committed as bits."""
    lines = (HERE / "fixtures" / "paper_seed7_rewards.txt").read_text().split("\n")
    assert lines[0] == f"# aris model version {aris.MODEL_VERSION}"
    want = [int(x, 16) for x in lines[1:] if x]
    env = aris.ArisEnv()
    env.reset(seed=7)
    got = []
    for t in range(60):
        a = np.array([((7 * t + 3 * k) % 9) / 4.0 - 1.0 for k in range(7)], dtype=np.float32)
        _, r, _, _, _ = env.step(a)
        got.append(np.float64(r).view(np.uint64).item())
    assert got == want


def test_bad_config_and_bad_actions_raise_named_errors():
    with pytest.raises(ValueError, match=r"`scenario.k_users` \(0\)"):
        aris.ArisEnv({"scenario.k_users": 0})
    with pytest.raises(ValueError, match="nosuch"):
        aris.ArisEnv({"nosuch.key": 1})
    with pytest.raises(ValueError, match="n_elementz"):
        aris.ArisEnv(scenario__n_elementz=40)
    with pytest.raises(ValueError, match=r"`uav.mass_kg` \(1000"):
        aris.ArisEnv({"uav.mass_kg": 1000})
    assert aris.ArisEnv({"uav.mass_kg": 1000, "allow_unphysical": True}).action_space.shape == (7,)
    with pytest.raises(ValueError, match="no-such-file.toml"):
        aris.ArisEnv("no-such-file.toml")
    # Sizes the machine cannot hold are refused before anything is allocated, instead of
    # killing the interpreter.
    with pytest.raises(ValueError, match=r"`scenario.n_elements` \(1000000000\): the configuration needs about"):
        aris.ArisEnv({"scenario.n_elements": 10**9})
    with pytest.raises(ValueError, match=r"over the limit"):
        aris.VectorArisEnv(4096, {"scenario.n_elements": 4 * 10**6})
    env = aris.ArisEnv()
    env.reset(seed=1)
    bad = np.zeros(7, dtype=np.float32)
    bad[2] = 2.0
    with pytest.raises(ValueError, match=r"`action\[2\]` \(2\) must be finite and lie in \[-1, 1\]"):
        env.step(bad)
    bad[2] = 1.1  # named as given, not as the float32's widening 1.100000023841858
    with pytest.raises(ValueError, match=r"`action\[2\]` \(1.1\) must"):
        env.step(bad)
    with pytest.raises(ValueError, match="has 3 entries"):
        env.step(np.zeros(3, dtype=np.float32))


def test_config_files_and_overrides():
    paper = aris.ArisEnv(str(ROOT / "configs" / "paper.toml"))
    assert paper.config_toml == aris.ArisEnv().config_toml
    # The recipe's environment, from its run configuration file or its registered id.
    recipe = aris.ArisEnv(str(ROOT / "configs" / "aris.toml"))
    assert gym.make("aris/Recipe-v0").unwrapped.config_toml == recipe.config_toml
    assert recipe.action_space.shape == (3,), "the recipe fixes the phases"
    big = aris.ArisEnv(scenario__n_elements=80)
    assert "n_elements = 80" in big.config_toml


def test_the_vector_env_equals_n_single_envs_with_next_step_autoreset():
    n = 3
    venv = aris.VectorArisEnv(n)
    singles = [aris.ArisEnv() for _ in range(n)]
    obs, _ = venv.reset(seed=10)
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=10 + i)
        assert np.array_equal(obs[i], o)
    rng = np.random.default_rng(0)
    done = [False] * n
    for t in range(62):
        a = rng.uniform(-1, 1, size=(n, 7)).astype(np.float32)
        obs, rew, term, trunc, infos = venv.step(a)
        for i, e in enumerate(singles):
            if done[i]:
                o, _ = e.reset()
                assert rew[i] == 0.0 and not term[i] and not trunc[i]
                done[i] = False
            else:
                o, r, te, tr, info = e.step(a[i])
                assert rew[i] == r and term[i] == te and trunc[i] == tr
                assert infos["sum_rate"][i] == info["sum_rate"]
                done[i] = te or tr
            assert np.array_equal(obs[i], o), (t, i)
    assert t == 61 and not any(done)


def test_the_vector_env_takes_a_list_of_seeds():
    venv = aris.VectorArisEnv(3)
    venv.reset(seed=[5, 9, 2])
    # The start observation does not depend on the seed; the first slot's fading does.
    _, rewards, _, _, _ = venv.step(np.zeros((3, 7), dtype=np.float32))
    for i, s in enumerate([5, 9, 2]):
        single = aris.ArisEnv()
        single.reset(seed=s)
        assert rewards[i] == single.step(np.zeros(7, dtype=np.float32))[1]
    assert len(set(rewards)) == 3
    with pytest.raises(ValueError, match="seed list has 2 entries; the environment takes 3"):
        venv.reset(seed=[1, 2])


def test_the_vector_env_refuses_bad_shapes():
    venv = aris.VectorArisEnv(2)
    venv.reset(seed=1)
    with pytest.raises(ValueError, match="actions array"):
        venv.step(np.zeros((2, 6), dtype=np.float32))
    with pytest.raises(ValueError, match=r"`n` \(0\)"):
        aris.VectorArisEnv(0)


def test_a_bad_action_in_the_vector_env_names_it_and_steps_nothing():
    venv, single = aris.VectorArisEnv(2), aris.ArisEnv()
    venv.reset(seed=4)
    single.reset(seed=4)
    bad = np.zeros((2, 7), dtype=np.float32)
    bad[1, 3] = 1.1
    with pytest.raises(ValueError, match=r"environment 1: `action\[3\]` \(1.1\) must be finite"):
        venv.step(bad)
    # Environment 0 did not step: its next step is still the episode's first.
    obs, *_ = venv.step(np.zeros((2, 7), dtype=np.float32))
    o, *_ = single.step(np.zeros(7, dtype=np.float32))
    assert np.array_equal(obs[0], o)


def _target_dir():
    """Where cargo puts its build: ARIS_TARGET_DIR (scripts/test sets it), CARGO_TARGET_DIR,
    or cargo metadata's target_directory."""
    for var in ("ARIS_TARGET_DIR", "CARGO_TARGET_DIR"):
        if os.environ.get(var):
            return pathlib.Path(os.environ[var])
    try:
        meta = subprocess.run(["cargo", "metadata", "--format-version", "1", "--no-deps"], cwd=ROOT,
                              capture_output=True, text=True, check=True).stdout
        return pathlib.Path(json.loads(meta)["target_directory"])
    except (OSError, subprocess.CalledProcessError, ValueError, KeyError):
        return ROOT / "target"


def _xtask():
    target = _target_dir()
    for profile in ("debug", "release"):
        p = target / profile / "xtask"
        if p.exists():
            return p
    return None


def test_references_equal_the_rust_numbers():
    rows = aris.references(seeds=[1, 2], cem_iterations=1)
    ids = [r["id"] for r in rows]
    assert ids == ["hover", "hover-phase-optimized", "go-to-best", "go-to-best-fixed-phases",
                   "planned", "planned-fixed-phases"]
    by_id = {r["id"]: r for r in rows}
    assert by_id["go-to-best"]["mean_sum_rate"] > by_id["hover"]["mean_sum_rate"]
    xtask = _xtask()
    if xtask is None:
        if os.environ.get("CI"):
            pytest.fail(f"{_target_dir()}/*/xtask is missing: scripts/test builds it with cargo test first")
        pytest.skip(f"no xtask binary under {_target_dir()} (run cargo test --workspace first)")
    out = subprocess.run(
        [str(xtask), "references", "--episodes", "2", "--cem-iterations", "1", "--exact"],
        capture_output=True, text=True, check=True,
    ).stdout
    exact = [line.split() for line in out.splitlines() if line.startswith("exact ")]
    assert [e[1] for e in exact] == ids
    keys = ("mean_sum_rate", "std_sum_rate", "mean_return", "mean_energy_j", "mean_violations")
    for e in exact:
        for k, v in zip(keys, e[2:]):
            assert by_id[e[1]][k] == float(v), (e[1], k)


def test_an_ids_own_settings_survive_a_config_given_to_make():
    nt = gym.make("aris/NoTilt-v0", config={"scenario.height_m": 150.0}).unwrapped
    assert 'name = "no-tilt"' in nt.config_toml and "height_m = 150.0" in nt.config_toml
    recipe = gym.make("aris/Recipe-v0", config={"scenario.height_m": 150.0})
    assert recipe.action_space.shape == (3,), "the recipe's fixed phases are kept"
    # A config dict overrides the id's settings where both name a key.
    paper = gym.make("aris/NoTilt-v0", config={"scheme.name": "proposed"}).unwrapped
    assert 'name = "proposed"' in paper.config_toml


def test_numpy_scalars_are_configuration_values():
    env = aris.ArisEnv({"scenario.height_m": np.float64(150.0), "scenario.n_elements": np.int64(80)})
    assert "height_m = 150.0" in env.config_toml and "n_elements = 80" in env.config_toml


def test_unseeded_first_resets_draw_from_entropy_so_copies_differ():
    zeros = np.zeros(7, dtype=np.float32)

    def first_reward(env):
        env.reset()
        return env.step(zeros)[1]

    assert len({first_reward(aris.ArisEnv()) for _ in range(3)}) == 3
    venv = aris.VectorArisEnv(3)
    venv.reset()
    _, rewards, _, _, _ = venv.step(np.zeros((3, 7), dtype=np.float32))
    assert len(set(rewards)) == 3, rewards
    # Gymnasium's own vectorization and SB3's make_vec_env reset each copy without a seed.
    sync = gym.make_vec("aris/Paper-v0", num_envs=3, vectorization_mode="sync")
    sync.reset()
    _, rewards, _, _, _ = sync.step(np.zeros((3, 7), dtype=np.float32))
    assert len(set(rewards)) == 3, rewards
    # After the first reset, seedless resets continue the environment's own stream.
    env = aris.ArisEnv()
    env.reset(seed=11)
    env.reset()
    again = aris.ArisEnv()
    again.reset(seed=11)
    again.reset()
    assert env.step(zeros)[1] == again.step(zeros)[1]


def test_seeds_and_action_shapes_are_checked():
    env, venv = aris.ArisEnv(), aris.VectorArisEnv(3)
    for bad in (-1, 2**64, 1.5, "7"):
        with pytest.raises(ValueError, match="`seed`"):
            env.reset(seed=bad)
        with pytest.raises(ValueError, match="`seed`"):
            venv.reset(seed=bad)
    env.reset(seed=2**64 - 1)
    with pytest.raises(ValueError, match=r"`seed` \(18446744073709551615\) \+ 2"):
        venv.reset(seed=2**64 - 1)
    with pytest.raises(ValueError, match=r"`seed\[1\]` \(-3\)"):
        venv.reset(seed=[1, -3, 2])
    venv.reset(seed=1)
    for shape in ((7, 3), (21,)):
        with pytest.raises(ValueError, match=r"shape \(.*\); the environments take \(3, 7\)"):
            venv.step(np.zeros(shape, dtype=np.float32))
    _, _, _, _, infos = venv.step(np.zeros((3, 7), dtype=np.float32))
    assert infos["_sum_rate"].dtype == np.bool_ and infos["_sum_rate"].all()


def test_make_vec_gives_the_rust_vector_env_with_the_ids_settings():
    venv = gym.make_vec("aris/Recipe-v0", num_envs=4)
    assert isinstance(venv, aris.VectorArisEnv) and venv.num_envs == 4
    assert venv.single_action_space.shape == (3,), "the recipe's settings reach the vector env"
    nt = gym.make_vec("aris/NoTilt-v0", num_envs=2, config={"scenario.height_m": 150.0})
    assert isinstance(nt, aris.VectorArisEnv)
    nt.reset(seed=3)
    _, rewards, _, _, _ = nt.step(np.zeros((2, 7), dtype=np.float32))
    single = gym.make("aris/NoTilt-v0", config={"scenario.height_m": 150.0})
    single.reset(seed=4)
    assert rewards[1] == single.step(np.zeros(7, dtype=np.float32))[1]
