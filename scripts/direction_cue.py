"""How much the raw binaural observation says about the goal's direction (issue 33, exploratory).

Walks random agents through the homes of one scene set with the Python environments, records
at every step the spectrogram and the goal's direction relative to the agent (`pointgoal`'s
angle), and fits linear probes on simple features of the observation alone:

- the interaural level difference per frequency band (left minus right ear, mean over time of
  the log1p spectrogram: 65 values at 16 kHz), and
- the same plus each ear's band means (195 values);
- the ILD per band over the first three frames only (the onset: each step's second of audio is
  the start of the source convolved with the response, so the direct sound leads), the ILD per
  frame (26 values), and the ILD of every cell (65 x 26).

Probes are least-squares linear classifiers (ridge), fitted on the `--fit` homes and scored on
the `--score` homes, for two targets: is the goal to the agent's left or right (chance 0.5; a
free-field ILD decides it), and in which quadrant (ahead, right, behind, left; chance 0.25;
binaural level cues cannot tell ahead from behind, so about 0.5 is their ceiling). Also the
correlation of the broadband ILD with sin(angle), each probe's accuracy split by distance, and
the left/right probes against the first step of a shortest path (`info["path_heading"]`) where
it turns left or right, instead of the straight line to the goal.

    python scripts/direction_cue.py [--steps 6000] [--fit val] [--score test] [--sounds train] [--json OUT]

Needs the package (`pip install ./bindings/python`). Seeded: the same arguments print the same
numbers.
"""

import argparse
import json

import numpy as np

import avn


def collect(scenes, sounds, steps, seed):
    """`steps` observations of random walks (FORWARD 60 %, LEFT/RIGHT 20 % each, never STOP),
    8 environments; returns spectrograms (n, 2, F, T) and goal angles and distances."""
    env = avn.VectorAudioGoalEnv(8, seed=seed, scenes=scenes, sounds=sounds, depth=False,
                                 pointgoal=True, episodes_per_scene=50, max_steps=60)
    obs, info = env.reset()
    rng = np.random.default_rng(seed)
    specs, pg, path = [], [], []
    while len(specs) * 8 < steps:
        specs.append(obs["spectrogram"].copy())
        pg.append(obs["pointgoal"].copy())
        # The first step of a shortest path relative to the heading: 0 ahead, 1 right, 2
        # behind, 3 left (-1 on the goal).
        rel = np.where(info["path_heading"] < 0, -1, (info["path_heading"] - info["heading"]) % 4)
        path.append(rel)
        a = rng.choice([1, 1, 1, 2, 3], size=8)
        obs, _, _, _, info = env.step(a)
    spec = np.concatenate(specs)[:steps]
    pg = np.concatenate(pg)[:steps]
    path = np.concatenate(path)[:steps]
    # pointgoal = [rho, -phi], phi = atan2(dx, -dz) in habitat's agent frame (x to the right,
    # -z ahead): phi is the goal's bearing, 0 ahead, positive clockwise (to the right).
    rho, angle = pg[:, 0], -pg[:, 1]
    return spec, angle, rho, path


def features(spec):
    left, right = spec[:, 0].mean(-1), spec[:, 1].mean(-1)  # (n, F): band means over time
    ild = left - right
    tf = spec[:, 0] - spec[:, 1]  # (n, F, T): the level difference in every cell
    return {
        "ild": ild,
        "ild+bands": np.concatenate([ild, left, right], 1),
        # The first frames: the direct sound arrives before the reverberation builds up.
        "ild_onset": tf[:, :, :3].mean(-1),
        "ild_per_frame": tf.mean(1),
        "ild_cells": tf.reshape(len(tf), -1),
        # The level ratio per band in dB, from the magnitudes (expm1 undoes log1p): scale-free,
        # where the log1p differences above shrink with the level (log1p(x) ~ x for x << 1).
        "ild_db": 10 * np.log10((np.expm1(spec[:, 0]) ** 2).mean(-1) + 1e-12)
        - 10 * np.log10((np.expm1(spec[:, 1]) ** 2).mean(-1) + 1e-12),
    }


def side_label(angle):
    """1 where the goal is to the agent's right (sin > 0), 0 to its left."""
    return (np.sin(angle) > 0).astype(int)


def quadrant_label(angle):
    """0 ahead, 1 right, 2 behind, 3 left (each a 90-degree sector centred on its direction)."""
    a = np.mod(angle + np.pi / 4, 2 * np.pi)
    return (a // (np.pi / 2)).astype(int) % 4


def ridge_classifier(x, y, k, lam=1.0):
    """One-vs-rest least squares on standardised features; returns a predict function."""
    mu, sd = x.mean(0), x.std(0) + 1e-6
    z = np.c_[(x - mu) / sd, np.ones(len(x))]
    t = np.eye(k)[y] * 2 - 1
    w = np.linalg.solve(z.T @ z + lam * np.eye(z.shape[1]), z.T @ t)

    def predict(xs):
        zs = np.c_[(xs - mu) / sd, np.ones(len(xs))]
        return (zs @ w).argmax(1)

    return predict


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=6000)
    p.add_argument("--fit", default="val")
    p.add_argument("--score", default="test")
    p.add_argument("--sounds", default="train")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json")
    a = p.parse_args()
    fit_spec, fit_angle, _, fit_path = collect(a.fit, a.sounds, a.steps, a.seed)
    sc_spec, sc_angle, sc_rho, sc_path = collect(a.score, a.sounds, a.steps, a.seed + 1)
    fit_f, sc_f = features(fit_spec), features(sc_spec)
    out = {"steps": a.steps, "fit": a.fit, "score": a.score, "sounds": a.sounds, "seed": a.seed}
    broadband = sc_f["ild"].mean(1)
    out["corr_broadband_ild_sin_angle"] = float(np.corrcoef(broadband, np.sin(sc_angle))[0, 1])
    e = np.expm1(sc_spec) ** 2
    broadband_db = 10 * np.log10(e[:, 0].sum((1, 2)) / e[:, 1].sum((1, 2)))
    out["corr_broadband_ild_db_sin_angle"] = float(np.corrcoef(broadband_db, np.sin(sc_angle))[0, 1])
    for name, within in (("within_1.5m", sc_rho <= 1.5), ("beyond_4m", sc_rho > 4.0)):
        out[f"corr_broadband_ild_db_sin_angle_{name}"] = float(
            np.corrcoef(broadband_db[within], np.sin(sc_angle[within]))[0, 1]
        )
    out["broadband_ild_db_abs_median"] = float(np.median(np.abs(broadband_db)))
    out["spectrogram_mean"] = float(sc_spec.mean())
    out["spectrogram_p99"] = float(np.quantile(sc_spec, 0.99))
    # Against the shortest path's first step instead of the straight line (sound from a goal in
    # another room arrives through the door): left/right where the path turns left or right.
    lr = (sc_path == 1) | (sc_path == 3)
    out["share_path_left_or_right"] = float(lr.mean())
    out["corr_broadband_ild_db_path_side"] = float(
        np.corrcoef(broadband_db[lr], np.where(sc_path[lr] == 1, 1.0, -1.0))[0, 1]
    )
    fit_lr = (fit_path == 1) | (fit_path == 3)
    for name in ("ild", "ild_onset", "ild_db"):
        predict = ridge_classifier(fit_f[name][fit_lr], (fit_path[fit_lr] == 1).astype(int), 2)
        out[f"path_side_{name}"] = float((predict(sc_f[name][lr]) == (sc_path[lr] == 1)).mean())
    near = sc_rho <= np.median(sc_rho)
    out["median_distance_m"] = float(np.median(sc_rho))
    for name in fit_f:
        for target, label, k in (("side", side_label, 2), ("quadrant", quadrant_label, 4)):
            predict = ridge_classifier(fit_f[name], label(fit_angle), k)
            hit = predict(sc_f[name]) == label(sc_angle)
            out[f"{target}_{name}"] = float(hit.mean())
            out[f"{target}_{name}_near"] = float(hit[near].mean())
            out[f"{target}_{name}_far"] = float(hit[~near].mean())
    for k, v in out.items():
        print(f"{k}: {v:.3f}" if isinstance(v, float) else f"{k}: {v}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
