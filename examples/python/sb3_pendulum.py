"""Stable-Baselines3's SAC on Gymnasium's Pendulum-v1 with rl-baselines3-zoo's hyperparameters,
the yardstick of ``cargo run --release -p aris-rl --example pendulum`` (same hyperparameters,
same evaluation: the deterministic policy's mean return over 10 episodes started from seeds
1000000 + i, after 20000 and 50000 steps).

    pip install stable-baselines3 torch gymnasium      # not in CI: torch is heavy
    python examples/python/sb3_pendulum.py --seeds 1 2 3 --at 20000 50000 \\
        --out results/pendulum/sb3_sac.csv

torch runs on one thread, as aris-rl's flex backend does. Writes ``seed,steps,mean_return,wall_s``
rows (the wall time of that seed's training so far).
"""

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import SAC

EVAL_SEED_BASE = 1_000_000


def evaluate(model, episodes: int = 10) -> float:
    env = gym.make("Pendulum-v1")
    returns = []
    for i in range(episodes):
        obs, _ = env.reset(seed=EVAL_SEED_BASE + i)
        total, done = 0.0, False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, r, terminated, truncated, _ = env.step(action)
            total += float(r)
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--at", type=int, nargs="+", default=[20_000, 50_000])
    p.add_argument("--out", default="")
    a = p.parse_args()
    torch.set_num_threads(1)
    rows = ["seed,steps,mean_return,wall_s"]
    for seed in a.seeds:
        env = gym.make("Pendulum-v1")
        # rl-baselines3-zoo's hyperparameters for SAC on Pendulum-v1: learning rate 1e-3, SB3's
        # defaults otherwise (256x256, batch 256, buffer 1e6, tau 0.005, gamma 0.99, 100
        # warm-up steps, one gradient step per step, automatic temperature).
        model = SAC("MlpPolicy", env, learning_rate=1e-3, seed=seed, device="cpu", verbose=0)
        started, done = time.perf_counter(), 0
        for target in a.at:
            model.learn(total_timesteps=target - done, reset_num_timesteps=False)
            done = target
            wall = time.perf_counter() - started
            ret = evaluate(model)
            print(f"seed {seed} steps {target}: mean return {ret:.1f} (wall {wall:.0f} s)", flush=True)
            rows.append(f"{seed},{target},{ret:.3f},{wall:.1f}")
    if a.out:
        with open(a.out, "w") as f:
            f.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
