"""Prototype, not the engine: the activity detector (src/engine/detect.ts) re-run offline over recorded
per-frame match statistics, to compare detector variants on the tuning side in seconds instead of a full
`eval --detect` per point. docs/detection.md, "How the detector was chosen".

  npm run build:node && node eval/experiments/detect-traces.mjs /tmp/t.json      # ~40 s, device input
  node scripts/python.mjs eval/experiments/detect-sim.py /tmp/t.json [tune|holdout|all]

The traces hold, per frame and database, per hand: the k matches' mean and nearest distance in the shared
metric (the scale pooledScale gave when recorded), and the search's own; and, per match, the squared shared
distance per feature group (positions, velocities, accelerations). The simulation mirrors detect.ts with
dt = 1/90; switch times concatenate two replays (the first ~9 frames of the second differ from the eval's
continuous replay, whose figure is the one reported). Variants found worse on the tuning side (kept as
functions): per-database standardised distances, a softmax classifier over every database's distance
statistics (fits its own tuning frames, falls below the plain rule in leave-one-replay-out), a vote over
the k nearest of the pooled matches, a bonus for matches that continue the last frame's.
"""
import json, sys, itertools
import numpy as np
import warnings
warnings.filterwarnings('ignore', category=RuntimeWarning)  # all-NaN slices: a hand without matches

T = json.load(open(sys.argv[1]))
side = sys.argv[2] if len(sys.argv) > 2 else 'tune'
acts = T['activities']; n = len(acts); S = T['S']; K, G = 20, 3
reps = []
for r in T['replays']:
    segs, cur = [], []
    for f in r['frames']:
        if f == 'reset': segs.append(np.array(cur, dtype=float)); cur = []
        else: cur.append([np.nan if x is None else x for x in f])
    reps.append(dict(a=r['activity'], name=r['name'], side=r['side'], segs=segs))
groups = np.fromfile(sys.argv[1].replace('.json', '.groups.f32'), dtype=np.float32).reshape(-1, n, 2, K, G)
gmap, i = {}, 0
for r in reps:
    for seg in r['segs']: gmap[id(seg)] = groups[i:i + len(seg)]; i += len(seg)


def hands(L, R):
    return np.where(np.isnan(L), R, np.where(np.isnan(R), L, 0.5 * (L + R)))


def stat(seg, k):
    """k: 0 shared mean over the k matches, 1 shared nearest, 2 own mean, 3 own nearest; mean of the hands."""
    return hands(seg[:, [j * S + k for j in range(n)]], seg[:, [j * S + 4 + k for j in range(n)]])


def weighted_nearest(w):
    """log of the nearest match's shared distance with the feature groups weighted by w (relative to the recording's)."""
    w = np.asarray(w, dtype=np.float32)
    def f(seg):
        D = np.sqrt(np.einsum('tnhkg,g->tnhk', gmap[id(seg)], w))
        with np.errstate(all='ignore'):
            m = np.nanmin(D, axis=3)
        return np.log(np.maximum(hands(m[:, :, 0], m[:, :, 1]), 1e-4))
    return f


def sim(C, tau=0.2, margin=0.05, hold=0.25, warmup=0.5, missing=15.0, grow=True, raw=False, dt=1 / 90, pre=None):
    """detect.ts ActivityDetector.update over frames of costs C (log distances; NaN: no match).
    raw: the detector before (raw distances, a relative margin)."""
    a = 1 - np.exp(-dt / tau); miss = missing if raw else np.log(missing)
    if raw: C = np.exp(C)
    out = np.full(len(C), -1); s, ch, age = (None, -1, 0.0) if pre is None else pre; chal, h = -1, 0.0
    for t in range(len(C)):
        d = C[t]
        if np.all(np.isnan(d)): out[t] = ch; continue
        d = np.where(np.isnan(d), miss, d); age += dt
        aa = max(a, dt / age) if grow else a
        s = d.copy() if s is None else s + (d - s) * aa
        b = int(np.argmin(s))
        if ch < 0 or age < warmup: ch = b
        elif b != ch and (s[b] < (1 - margin) * s[ch] if raw else s[b] < s[ch] - margin):
            if b != chal: chal, h = b, 0.0
            h += dt
            if h >= hold: ch, chal, h = b, -1, 0.0
        else: chal, h = -1, 0.0
        out[t] = ch
    return out, (s, ch, age)


def evaluate(cost, side, **p):
    conf = np.zeros((n, n)); trials = []; best = {}
    for r in reps:
        if side != 'all' and r['side'] != side: continue
        cnt = np.zeros(n)
        for seg in r['segs']:
            ch, _ = sim(cost(seg), **p); cnt += np.bincount(ch[ch >= 0], minlength=n)
        conf[r['a']] += cnt; share = cnt[r['a']] / max(1, cnt.sum())
        trials.append((r['name'], r['a'], int(np.argmax(cnt)), share))
        if r['a'] not in best or share > best[r['a']][0]: best[r['a']] = (share, r)
    sw = []
    for A, B in itertools.permutations(best, 2):
        chA, st = sim(cost(best[A][1]['segs'][0]), **p)
        if chA[-1] != A: sw.append(None); continue
        chB, _ = sim(cost(best[B][1]['segs'][0]), pre=st, **{**p, 'warmup': 0})
        idx = np.where(chB == B)[0]; sw.append(idx[0] / 90 if len(idx) else np.inf)
    acc = np.trace(conf) / conf.sum()
    bal = np.mean([conf[i, i] / conf[i].sum() for i in range(n) if conf[i].sum()])
    ok = sum(t[1] == t[2] for t in trials)
    times = [x for x in sw if x is not None and np.isfinite(x)]
    never = sum(1 for x in sw if x is not None and not np.isfinite(x))
    return acc, bal, ok, len(trials), (np.mean(times) if times else np.nan), (max(times) if times else np.nan), never


def report(label, cost, **p):
    acc, bal, ok, nt, mean, worst, never = evaluate(cost, side, **p)
    print(f'{label:48s} {side}: {100 * acc:5.1f} % of windows (balanced {100 * bal:5.1f} %), trials {ok}/{nt}, switch mean {mean:.2f} s, worst {worst:.2f} s, never {never}')


if __name__ == '__main__':
    # The steps of docs/detection.md, "How the detector was chosen" (weights relative to the recording's scale).
    report('before: mean over k, raw distance, missing 1000', lambda seg: np.log(stat(seg, 0)), missing=1e3, grow=False, raw=True)
    report('log nearest, missing 15, growing window', lambda seg: np.log(stat(seg, 1)))
    for tau, margin, hold in itertools.product([0.15, 0.2, 0.3], [0.02, 0.05, 0.1], [0.1, 0.25, 0.4]):
        report(f'  tau {tau} margin {margin} hold {hold}', lambda seg: np.log(stat(seg, 1)), tau=tau, margin=margin, hold=hold)
    for w in [(1, 1, 0), (1, 2, 0), (1, 2, 0.5), (1, 3, 1), (1, 4, 1), (1, 3, 1.5)]:
        report(f'group weights {w}', weighted_nearest(w))
