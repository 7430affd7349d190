"""Environment steps/s from Python (avn.VectorAudioGoalEnv, no learning) against the Rust loop's
environment part (bindings/python/examples/throughput.rs: the same environments stepped by
avn-env's VecEnv), run in turns so that both see the same machine load.

    python examples/python/throughput.py [--envs 8] [--steps 1000] [--rounds 3]

Needs the package installed (bindings/python: `pip install ./bindings/python`) and cargo.
Actions are uniform over FORWARD, LEFT, RIGHT (no STOP: episodes run to the step limit), the
same distribution on both sides.
"""

import argparse
import json
import os
import platform
import subprocess
import time
from pathlib import Path

import numpy as np

import avn

ROOT = Path(__file__).resolve().parents[2]


def python_side(n, steps, seed):
    env = avn.VectorAudioGoalEnv(n, seed=seed)
    env.reset()
    rng = np.random.default_rng(seed)
    actions = rng.integers(1, 4, size=(steps, n))
    start = time.perf_counter()
    for t in range(steps):
        env.step(actions[t])
    secs = time.perf_counter() - start
    return {"side": "python", "n_envs": n, "steps": steps, "seconds": secs,
            "env_steps_per_s": n * steps / secs}


def rust_side(n, steps, seed):
    out = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "--locked", "--example", "throughput", "--",
         str(n), str(steps), str(seed)],
        cwd=ROOT / "bindings" / "python", check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--envs", type=int, default=8)
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args()
    print(f"cpu: {cpu_model()}, {os.cpu_count()} cores; {a.envs} envs x {a.steps} steps per run")
    ratios = []
    for r in range(a.rounds):
        rust = rust_side(a.envs, a.steps, r)
        py = python_side(a.envs, a.steps, r)
        ratios.append(py["env_steps_per_s"] / rust["env_steps_per_s"])
        print(f"round {r}: rust {rust['env_steps_per_s']:.0f} steps/s, "
              f"python {py['env_steps_per_s']:.0f} steps/s, python/rust {ratios[-1]:.3f}")
    print(f"python/rust: median {np.median(ratios):.3f} (min {min(ratios):.3f}, max {max(ratios):.3f})")


if __name__ == "__main__":
    main()
