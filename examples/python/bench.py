"""Steps per second of the aris environment from Python: the single env and the vector env.

    python examples/python/bench.py            # after `maturin develop --release`

Random actions in [-1, 1]; the single env through ``aris.ArisEnv.step`` (one call per step),
the vector env through ``aris.VectorArisEnv.step`` (one call per n steps, the GIL released).
Each row is the median of 5 timed runs. Numbers are for the build installed (use --release).
"""

import time

import numpy as np

import aris


def median_rate(run, steps: int, repeats: int = 5) -> float:
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        run(steps)
        rates.append(steps / (time.perf_counter() - t))
    return float(np.median(rates))


def single(config=None):
    env = aris.ArisEnv(config)
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(600, env.action_space.shape[0])).astype(np.float32)

    def run(steps):
        for t in range(steps):
            _, _, term, trunc, _ = env.step(actions[t % 600])
            if term or trunc:
                env.reset()

    return run


def vector(n: int, config=None):
    venv = aris.VectorArisEnv(n, config, copy=False)
    venv.reset(seed=1)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(64, n, venv.single_action_space.shape[0])).astype(np.float32)

    def run(steps):
        for t in range(steps // n):
            venv.step(actions[t % 64])

    return run


def main() -> None:
    print("| loop | env steps/s | µs per env step |")
    print("|---|---|---|")
    r = median_rate(single(), 6000)
    print(f"| ArisEnv.step | {r:,.0f} | {1e6 / r:.1f} |")
    for n in (1, 8, 64):
        r = median_rate(vector(n), 6400 if n > 1 else 6000)
        print(f"| VectorArisEnv(n={n}).step | {r:,.0f} | {1e6 / r:.1f} |")


if __name__ == "__main__":
    main()
