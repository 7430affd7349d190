"""A minimal PPO agent in PyTorch (CPU) on avn.VectorAudioGoalEnv, then its success on the test
homes against the random agent's, on the same episodes.

    python examples/python/ppo_minimal.py [--updates 500] [--envs 16] [--seed 0] [--out DIR]

The network reads the binaural spectrogram and a 16 x 16 view of the depth image, remembers
with a GRU (as AV-NAV does), and acts over SoundSpaces' four actions. PPO with GAE (Schulman
et al. 2017) with avn's AV-NAV cpu settings (configs/av_nav_cpu.toml: clip 0.2, 2 epochs,
2 minibatches, entropy 0.02, Adam 7e-4, 512 frames per update; here 16 environments x 32
steps instead of 8 x 64, for fewer small PyTorch calls). Training runs on the 64 training homes
with the heard sound (the telephone, as that config); evaluation on the 20 test homes, 200
episodes (the same ones for both agents), the agent's actions sampled.
Writes `curve.png` (if matplotlib is installed) and `result.json` to --out.
"""

import argparse
import hashlib
import json
import math
import os
import time
from pathlib import Path

import numpy as np
import torch
from torch import nn

import avn


class Agent(nn.Module):
    """Spectrogram CNN + depth MLP + GRU, a policy head and a value head."""

    def __init__(self, spec_shape, depth=True, hidden=128):
        super().__init__()
        c, f, t = spec_shape
        self.audio = nn.Sequential(
            nn.Conv2d(c, 16, 5, stride=2), nn.ReLU(),
            nn.Conv2d(16, 32, 3, stride=2), nn.ReLU(),
            nn.Flatten(),
        )
        with torch.no_grad():
            n_audio = self.audio(torch.zeros(1, c, f, t)).shape[1]
        self.depth = nn.Sequential(nn.Flatten(), nn.Linear(256, 64), nn.ReLU()) if depth else None
        n_in = n_audio + (64 if depth else 0)
        self.embed = nn.Sequential(nn.Linear(n_in, hidden), nn.ReLU())
        self.gru = nn.GRUCell(hidden, hidden)
        self.pi = nn.Linear(hidden, 4)
        self.v = nn.Linear(hidden, 1)

    def embed_features(self, obs):
        parts = [self.audio(obs["spectrogram"])]
        if self.depth is not None:
            d = nn.functional.adaptive_avg_pool2d(obs["depth"].permute(0, 3, 1, 2), 16)
            parts.append(self.depth(d))
        return self.embed(torch.cat(parts, 1))

    def step(self, obs, h, masks):
        """One step of `n` environments: logits, value, the new memory (`masks` 0 at an
        episode's first step clears it)."""
        h = self.gru(self.embed_features(obs), h * masks[:, None])
        return self.pi(h), self.v(h).squeeze(1), h


def to_torch(obs):
    return {k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in obs.items()}


def evaluate(policy, n_episodes, seed, sounds, sampled=True):
    """Success and SPL over the first `n_episodes` episodes of 4 test environments (the same
    episodes for every policy with the same seed). `policy` None is the random agent."""
    env = avn.VectorAudioGoalEnv(4, seed=seed, scenes="test", sounds=sounds, depth=True)
    obs, _ = env.reset()
    rng = np.random.default_rng(seed)
    h = torch.zeros(4, policy.gru.hidden_size) if policy is not None else None
    masks = torch.zeros(4)
    done_per_env = [[] for _ in range(4)]
    need = math.ceil(n_episodes / 4)
    while min(len(d) for d in done_per_env) < need:
        if policy is None:
            actions = rng.integers(0, 4, size=4)
        else:
            with torch.no_grad():
                logits, _, h = policy.step(to_torch(obs), h, masks)
            dist = torch.distributions.Categorical(logits=logits)
            actions = (dist.sample() if sampled else logits.argmax(1)).numpy()
        obs, _, term, trunc, info = env.step(actions)
        ended = term | trunc
        masks = torch.from_numpy((~(ended | info["reset"])).astype(np.float32))
        for i in np.flatnonzero(ended):
            if len(done_per_env[i]) < need:
                done_per_env[i].append((info["success"][i], info["spl"][i]))
    rows = np.array([r for d in done_per_env for r in d[:need]][:n_episodes])
    mean = rows.mean(0)
    half = 1.96 * rows.std(0, ddof=1) / math.sqrt(len(rows))
    return {"episodes": len(rows), "success": float(mean[0]), "success_ci95": float(half[0]),
            "spl": float(mean[1]), "spl_ci95": float(half[1])}


def train(args):
    torch.manual_seed(args.seed)
    env = avn.VectorAudioGoalEnv(args.envs, seed=args.seed, scenes="train", sounds=args.sounds)
    spec_shape = env.single_observation_space["spectrogram"].shape
    agent = Agent(spec_shape)
    opt = torch.optim.Adam(agent.parameters(), lr=args.lr, eps=1e-5)
    n, T = args.envs, args.rollout
    obs, _ = env.reset()
    h = torch.zeros(n, agent.gru.hidden_size)
    masks = torch.zeros(n)
    curve, ended_success, start, update = [], [], time.time(), 0
    while update < args.updates:
        buf = {k: [] for k in ("obs", "masks", "a", "logp", "v", "r", "nonterm", "valid")}
        h0 = h.clone()
        for _ in range(T):
            o = to_torch(obs)
            with torch.no_grad():
                logits, v, h_new = agent.step(o, h, masks)
            dist = torch.distributions.Categorical(logits=logits)
            a = dist.sample()
            buf["obs"].append(o); buf["masks"].append(masks); buf["a"].append(a)
            buf["logp"].append(dist.log_prob(a)); buf["v"].append(v)
            obs, r, term, trunc, info = env.step(a.numpy())
            # An autoreset step (info["reset"]) belongs to no episode: no reward, no gradient.
            reset = torch.from_numpy(info["reset"])
            buf["valid"].append((~reset).float())
            buf["r"].append(torch.from_numpy(r) * ~reset)
            buf["nonterm"].append(torch.from_numpy(~(term | trunc | info["reset"])).float())
            masks = torch.from_numpy(~(info["reset"])).float()
            h = h_new
            for i in np.flatnonzero(term | trunc):
                ended_success.append(float(info["success"][i]))
        with torch.no_grad():
            _, last_v, _ = agent.step(to_torch(obs), h, masks)
        adv = torch.zeros(T, n)
        gae = torch.zeros(n)
        for t in reversed(range(T)):
            next_v = last_v if t == T - 1 else buf["v"][t + 1]
            delta = buf["r"][t] + args.gamma * next_v * buf["nonterm"][t] - buf["v"][t]
            gae = delta + args.gamma * args.lam * buf["nonterm"][t] * gae
            adv[t] = gae
        values = torch.stack(buf["v"])
        returns = adv + values
        logp_old, actions = torch.stack(buf["logp"]), torch.stack(buf["a"])
        step_masks, valid = torch.stack(buf["masks"]), torch.stack(buf["valid"])
        for _ in range(args.epochs):
            for envs in torch.randperm(n).chunk(args.minibatches):
                # The encoders over every step at once, then the GRU step by step.
                nb = len(envs)
                o = {k: torch.stack([b[k][envs] for b in buf["obs"]]).flatten(0, 1)
                     for k in buf["obs"][0]}
                x = agent.embed_features(o).view(T, nb, -1)
                hh, hs = h0[envs], []
                for t in range(T):
                    hh = agent.gru(x[t], hh * step_masks[t, envs][:, None])
                    hs.append(hh)
                hs = torch.stack(hs)
                logits, v = agent.pi(hs), agent.v(hs).squeeze(-1)
                d = torch.distributions.Categorical(logits=logits)
                logp, ent = d.log_prob(actions[:, envs]), d.entropy()
                w = valid[:, envs]
                count = w.sum().clamp(min=1.0)
                a_mb = adv[:, envs]
                a_mb = (a_mb - (a_mb * w).sum() / count) / (a_mb[w > 0].std() + 1e-5)
                ratio = (logp - logp_old[:, envs]).exp()
                surr = torch.min(ratio * a_mb, ratio.clamp(1 - args.clip, 1 + args.clip) * a_mb)
                pg = -(surr * w).sum() / count
                vf = 0.5 * ((returns[:, envs] - v).pow(2) * w).sum() / count
                loss = pg + 0.5 * vf - args.entropy * (ent * w).sum() / count
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), 0.5)
                opt.step()
        update += 1
        recent = ended_success[-100:]
        curve.append((update * n * T, float(np.mean(recent)) if recent else 0.0))
        if update % 10 == 0:
            print(f"update {update}: {update * n * T} frames, {time.time() - start:.0f} s, "
                  f"training success (last 100 episodes) {curve[-1][1]:.3f}", flush=True)
    return agent, curve, update * n * T


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--updates", type=int, default=500, help="PPO updates of envs x rollout frames")
    p.add_argument("--envs", type=int, default=16)
    p.add_argument("--rollout", type=int, default=32)
    p.add_argument("--epochs", type=int, default=2)
    p.add_argument("--lr", type=float, default=7e-4)
    p.add_argument("--sounds", default="heard", help="training sounds")
    p.add_argument("--eval-sounds", default="heard", help="test sounds (test: the unheard ones)")
    p.add_argument("--minibatches", type=int, default=2)
    p.add_argument("--clip", type=float, default=0.2)
    p.add_argument("--entropy", type=float, default=0.02)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--lam", type=float, default=0.95)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=1, help="PyTorch threads (the environments step on all cores)")
    p.add_argument("--eval-episodes", type=int, default=200)
    p.add_argument("--out", type=Path, default=Path("ppo_minimal_out"))
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    start = time.time()
    agent, curve, frames = train(args)
    minutes = (time.time() - start) / 60
    trained = evaluate(agent, args.eval_episodes, 1000, args.eval_sounds)
    random = evaluate(None, args.eval_episodes, 1000, args.eval_sounds)
    # The trained weights' digest: the same seed on the same PyTorch build gives the same one.
    digest = hashlib.sha256(b"".join(p.detach().numpy().tobytes() for p in agent.parameters()))
    result = {"frames": frames, "training_minutes": round(minutes, 2), "seed": args.seed,
              "weights_sha256": digest.hexdigest(),
              "torch": torch.__version__, "threads": args.threads,
              "sounds": args.sounds, "eval_sounds": args.eval_sounds,
              "trained": trained, "random": random}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "result.json").write_text(json.dumps(result, indent=2))
    print(json.dumps(result, indent=2))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        x, y = zip(*curve)
        plt.figure(figsize=(6, 3.5))
        plt.plot(x, y)
        plt.xlabel("frames"); plt.ylabel("training success (last 100 episodes)")
        plt.title(f"PPO on avn.VectorAudioGoalEnv, seed {args.seed}")
        plt.tight_layout()
        plt.savefig(args.out / "curve.png", dpi=120)
    except ImportError:
        print("matplotlib not installed: no curve.png")


if __name__ == "__main__":
    main()
