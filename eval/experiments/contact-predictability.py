"""Diagnostic, not the engine: how well can a planted foot be told from what a headset and two controllers see?

Issue 11's skate target asks the avatar's ankles to stand still on the frames where the *truth's* ankle is
planted (eval/metrics.ts footSkateSum: horizontally slower than 15 cm/s and lower than 15 cm). The foot lock can
only hold a foot it believes planted, so its skate is bounded by how well "planted" can be predicted from the
input. This measures that directly, per activity, leave one trial out (and leave one subject out where an
activity has two), on the mocap itself (ideal input: no device noise, no latency — an upper bound):

  - the label: the metric's own planted rule on each ankle;
  - the predictor: the k = 20 nearest frames of the other trials (plain Euclidean kNN, majority vote), fixed in
    advance, nothing tuned;
  - the signals, each over the last 0.36 s (8 samples, every 4th 90 Hz frame), in the head's yaw frame:
    `hands`   both hands relative to the head (what the engine's search matches, over a longer window),
    `head`    the head's own displacement (its bob and sway: a step shows in both),
    `both`    the two together;
  - the figures: recall (share of planted ankle-frames predicted planted), precision, accuracy, and the base
    rate (share planted). A predictor that knows nothing has recall = precision = base rate.

  node scripts/python.mjs eval/experiments/contact-predictability.py [activity …]   (needs ../shared/mocap)

Results (session 6, 2026-12-18) are in docs/evaluation.md, "Foot lock round 4".
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from ingest.build import process_trial  # noqa: E402
from ingest.config import BuildConfig, load_catalogue, plan  # noqa: E402
from ingest.rotations import yaw_of_quat  # noqa: E402
from ingest.skeleton import J, load_tables  # noqa: E402

SOURCE = ROOT.parent / 'shared' / 'mocap'
STEP, SAMPLES, K = 4, 8, 20
PLANTED_SPEED, PLANTED_HEIGHT = 0.15, 0.15  # eval/metrics.ts PLANTED_*
SIGNALS = ('hands', 'head', 'both')


def clip_frames(clip, fs: float):
    """Per frame t ≥ STEP·SAMPLES: the three signals' vectors and the two ankles' planted flags."""
    pos = clip.positions.astype(np.float64)
    head = pos[:, J['head']]
    yaw = yaw_of_quat(clip.head_quat)
    first = STEP * SAMPLES
    ts = np.arange(first, pos.shape[0])
    c, s = np.cos(yaw[ts]), np.sin(yaw[ts])
    # World → the head's yaw frame (rotation about +Y by −yaw), applied to horizontal components.
    def to_yaw(v):  # v: (T, n, 3)
        x, z = v[..., 0], v[..., 2]
        return np.stack([c[:, None] * x - s[:, None] * z, v[..., 1], s[:, None] * x + c[:, None] * z], axis=-1)
    lags = STEP * np.arange(1, SAMPLES + 1)
    head_d = to_yaw(head[ts[:, None] - lags] - head[ts][:, None])
    hands = []
    for name in ('leftHand', 'rightHand'):
        rel = pos[ts[:, None] - np.arange(0, SAMPLES) * STEP, J[name]] - head[ts[:, None] - np.arange(0, SAMPLES) * STEP]
        hands.append(to_yaw(rel))
    hands = np.concatenate(hands, axis=1)
    # Head displacements are a few centimetres, hand offsets tens of centimetres: weight the head ×3 so neither
    # group drowns the other in `both` (a fixed choice, not tuned).
    sig = {'hands': hands.reshape(len(ts), -1), 'head': 3 * head_d.reshape(len(ts), -1)}
    sig['both'] = np.concatenate([sig['hands'], sig['head']], axis=1)
    planted = []
    for name in ('leftFoot', 'rightFoot'):
        a = pos[:, J[name]]
        v = np.hypot(a[ts, 0] - a[ts - 1, 0], a[ts, 2] - a[ts - 1, 2]) * fs
        planted.append((v < PLANTED_SPEED) & (a[ts, 1] < PLANTED_HEIGHT))
    return sig, np.stack(planted, axis=1)


def knn_predict(train_x, train_y, test_x):
    out = np.zeros((test_x.shape[0], train_y.shape[1]), dtype=bool)
    for a in range(0, test_x.shape[0], 400):
        d = ((test_x[a:a + 400, None, :] - train_x[None]) ** 2).sum(-1)
        nn = np.argpartition(d, K, axis=1)[:, :K]
        out[a:a + 400] = train_y[nn].mean(axis=1) > 0.5
    return out


def evaluate(groups, key_of):
    """Leave one group (trial or subject) out: recall, precision, accuracy, base rate, per signal."""
    keys = sorted({key_of(g) for g in groups})
    if len(keys) < 2:
        return None
    res = {}
    for sig in SIGNALS:
        tp = fp = fn = tn = 0
        for k in keys:
            train = [g for g in groups if key_of(g) != k]
            test = [g for g in groups if key_of(g) == k]
            # Every second training frame: neighbouring frames are near-duplicates, and it halves the time.
            tx = np.concatenate([g['sig'][sig][::2] for g in train]); ty = np.concatenate([g['planted'][::2] for g in train])
            for g in test:
                p, y = knn_predict(tx, ty, g['sig'][sig]), g['planted']
                tp += int((p & y).sum()); fp += int((p & ~y).sum()); fn += int((~p & y).sum()); tn += int((~p & ~y).sum())
        n = tp + fp + fn + tn
        res[sig] = {'recall': tp / max(1, tp + fn), 'precision': tp / max(1, tp + fp), 'accuracy': (tp + tn) / max(1, n),
                    'base': (tp + fn) / max(1, n), 'frames': n}
    return res


def main(argv: list[str]) -> int:
    if not SOURCE.is_dir():
        print(f'contact-predictability: no mocap at {SOURCE}', file=sys.stderr)
        return 2
    cfg, tables = BuildConfig(), load_tables()
    wanted = set(argv)
    for spec in plan(SOURCE, load_catalogue()):
        if not spec.trials or (wanted and spec.name not in wanted):
            continue
        groups = []
        for trial, path in spec.trials:
            t = process_trial(path, trial, cfg, tables, None, spec.contact, spec.floor)
            for c in t.clips:
                if c.positions.shape[0] <= STEP * SAMPLES + 1:
                    continue
                sig, planted = clip_frames(c, cfg.sample_rate)
                groups.append({'trial': trial, 'subject': t.subject, 'sig': sig, 'planted': planted})
        for protocol, key in (('crossTrial', lambda g: g['trial']), ('crossSubject', lambda g: g['subject'])):
            r = evaluate(groups, key)
            if r is None:
                continue
            line = '  '.join(f"{s} recall {v['recall']:.2f} precision {v['precision']:.2f} accuracy {v['accuracy']:.2f}" for s, v in r.items())
            print(f"{spec.name:<11} {protocol:<12} planted {r['hands']['base']:.2f} of {r['hands']['frames']} ankle-frames | {line}", flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
