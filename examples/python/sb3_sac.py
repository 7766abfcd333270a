"""Train Stable-Baselines3's SAC on ``aris/Paper-v0`` and evaluate it beside the references.

A cross-check of aris-rl's learner against the field's standard one on the same environment:
SB3's SAC with aris-rl's SAC hyperparameters (spec section 11: learning rate 5e-4, gamma 0.99,
tau 0.005, batch 256, buffer 5e5, 1000 warm-up steps, initial temperature 1, 256x256
networks), evaluated as ``cargo xtask eval --last`` evaluates a run: the deterministic
policy, 10 episodes on the evaluation physics, fading seeds 1000000 + i.

    pip install stable-baselines3 torch        # not in CI: torch is heavy
    python examples/python/sb3_sac.py --steps 30000 --seeds 1 2 3 --out sb3.json
    python examples/python/sb3_sac.py --env aris/Recipe-v0 --out sb3_recipe.json   # the recipe's MDP

Prints one row per seed and the references on the same seeds, and writes them as JSON.
"""

import argparse
import json
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import SAC

import aris

EVAL_SEED_BASE = 1_000_000


def evaluate(act, episodes: int, env_id: str) -> dict:
    """Deterministic episodes of ``act(obs) -> action`` on the evaluation physics of
    ``env_id`` and the evaluation seeds."""
    env = gym.make(env_id, role="evaluate").unwrapped
    rates, energy, violations, returns = [], [], [], []
    for i in range(episodes):
        obs, _ = env.reset(seed=EVAL_SEED_BASE + i)
        total, ret, viol = 0.0, 0.0, 0
        while True:
            obs, r, terminated, truncated, info = env.step(act(obs))
            total += info["sum_rate"]
            ret += r
            viol += info["violations"]
            if terminated or truncated:
                break
        rates.append(total)
        returns.append(ret)
        energy.append(info["energy_used_j"])
        violations.append(viol)
    return {
        "mean_sum_rate": float(np.mean(rates)),
        "std_sum_rate": float(np.std(rates)),
        "mean_return": float(np.mean(returns)),
        "mean_energy_j": float(np.mean(energy)),
        "mean_violations": float(np.mean(violations)),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--env", default="aris/Paper-v0", help="a registered aris id")
    p.add_argument("--steps", type=int, default=30_000)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--threads", type=int, default=1, help="torch threads (1: two runs share 2 cores)")
    p.add_argument("--out", default="sb3_sac.json")
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    rows = []
    for seed in args.seeds:
        env = gym.make(args.env)
        model = SAC(
            "MlpPolicy",
            env,
            learning_rate=5e-4,
            buffer_size=500_000,
            learning_starts=1000,
            batch_size=256,
            tau=0.005,
            gamma=0.99,
            ent_coef="auto_1.0",
            policy_kwargs={"net_arch": [256, 256]},
            seed=seed,
            device="cpu",
            verbose=0,
        )
        t = time.time()
        model.learn(total_timesteps=args.steps)
        wall = time.time() - t
        result = evaluate(lambda o: model.predict(o, deterministic=True)[0], args.episodes, args.env)
        result.update(env=args.env, seed=seed, steps=args.steps, train_wall_s=wall, steps_per_s=args.steps / wall)
        rows.append(result)
        print(f"SB3 SAC seed {seed}: {result['mean_sum_rate']:.1f} ± {result['std_sum_rate']:.1f}, "
              f"{result['mean_violations']:.2f} violations, {wall:.0f} s ({args.steps / wall:.0f} steps/s)", flush=True)
    seeds = [EVAL_SEED_BASE + i for i in range(args.episodes)]
    refs = aris.references(**gym.spec(args.env).kwargs, seeds=seeds)
    for r in refs:
        print(f"{r['name']}: {r['mean_sum_rate']:.1f} ± {r['std_sum_rate']:.1f}")
    with open(args.out, "w") as f:
        json.dump({"sb3_sac": rows, "references": refs}, f, indent=1)


if __name__ == "__main__":
    main()
