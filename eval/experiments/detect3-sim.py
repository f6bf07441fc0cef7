"""Prototype, not the engine: round 3 of the activity detector and the out-of-activity guard, re-run offline
over the traces of eval/experiments/detect-traces.mjs (docs/detection.md, "Round 3").

  npm run build:node && node eval/experiments/detect-traces.mjs /tmp/tune.json tune    # strict tuning side, ~15 s
  node scripts/python.mjs eval/experiments/detect3-sim.py /tmp/tune.json [REC]

REC: the DETECT_GROUP_WEIGHTS the traces were recorded with, e.g. 1,3,1 (default 0.5,3,0.5, src/engine/detect.ts
since round 3; round 3's grids were run on traces recorded with round 2's 1,3,1). The grids below are in
absolute weights.

Mirrors src/engine/detect.ts (online Viterbi over the activities, switch cost K) and src/engine/guard.ts (a
growing-then-sliding window of the per-frame log distances, lead > margin, glide 0.25 s) with dt = 1/90. The
window counts reproduce `npm run eval -- --detect --split tune` exactly; the switch times here replay the
second trial from a reset and are optimistic (the eval's continuous replay is the one reported).
Grids: the feature-group weights (relative to the recording's 1/3/1), the hand combination, K and the
no-match cost for the detector; the guard's window and margin, with its reaction time after a change.
"""
import sys, itertools, runpy
import numpy as np

trace = sys.argv[1]
REC = np.array([float(x) for x in (sys.argv[2] if len(sys.argv) > 2 else '0.5,3,0.5').split(',')])
sys.argv = ['detect-sim.py', trace, 'all']
g = runpy.run_path(__file__.replace('detect3-sim.py', 'detect-sim.py'), run_name='lib')
reps, n, S, gmap = g['reps'], g['n'], g['S'], g['gmap']
DT = 1 / 90


def cost(w=(1, 1, 1), meanlog=False):
    """Per frame and activity: log of the nearest match's distance with the groups weighted w (absolute); hands by mean (or mean of logs)."""
    w = np.asarray(np.asarray(w) / REC, dtype=np.float32)
    def f(seg):
        D = np.sqrt(np.einsum('tnhkg,g->tnhk', gmap[id(seg)], w))
        with np.errstate(all='ignore'):
            m = np.nanmin(D, axis=3)
        l, r = m[:, :, 0], m[:, :, 1]
        if meanlog:
            l, r = np.log(np.maximum(l, 1e-4)), np.log(np.maximum(r, 1e-4))
            return np.where(np.isnan(l), r, np.where(np.isnan(r), l, 0.5 * (l + r)))
        return np.log(np.maximum(np.where(np.isnan(l), r, np.where(np.isnan(r), l, 0.5 * (l + r))), 1e-4))
    return f


def viterbi(C, K=0.1, missing=15.0, pre=None):
    miss = np.log(missing); out = np.full(len(C), -1); V, ch = (None, -1) if pre is None else pre
    for t in range(len(C)):
        d = C[t]
        if np.all(np.isnan(d)): out[t] = ch; continue
        d = np.where(np.isnan(d), miss, d)
        V = np.zeros(n) if V is None else V
        V = DT * d + np.minimum(V, V.min() + K); V -= V.min()
        if ch < 0 or V[ch] > 0: ch = int(np.argmin(V))
        out[t] = ch
    return out, (V, ch)


def window(C, tau, missing=15.0):
    a = 1 - np.exp(-DT / tau); miss = np.log(missing); out = np.full(C.shape, np.nan); s = None; age = 0.0
    for t in range(len(C)):
        d = C[t]
        if np.all(np.isnan(d)):
            if s is not None: out[t] = s
            continue
        d = np.where(np.isnan(d), miss, d); age += DT
        s = d.copy() if s is None else s + (d - s) * max(a, DT / age)
        out[t] = s
    return out


def detection(c, K):
    conf = np.zeros((n, n)); ok = 0; best = {}
    for r in reps:
        cnt = np.zeros(n)
        for seg in r['segs']:
            ch, _ = viterbi(c(seg), K); cnt += np.bincount(ch[ch >= 0], minlength=n)
        conf[r['a']] += cnt; ok += int(np.argmax(cnt) == r['a']); share = cnt[r['a']] / max(1, cnt.sum())
        if r['a'] not in best or share > best[r['a']][0]: best[r['a']] = (share, r)
    sw = []
    for A, B in itertools.permutations(best, 2):
        chA, st = viterbi(c(best[A][1]['segs'][0]), K)
        if chA[-1] != A: continue
        chB, _ = viterbi(c(best[B][1]['segs'][0]), K, pre=st)
        idx = np.where(chB == B)[0]; sw.append(idx[0] / 90 if len(idx) else np.inf)
    return np.trace(conf) / conf.sum(), ok, len(reps), (np.mean([x for x in sw if np.isfinite(x)]) if sw else np.nan), (max(sw) if sw else np.nan)


def guard(c, tau, margin, glide=0.25):
    fell = np.zeros((n, n)); frames = np.zeros((n, n)); k = 1 - np.exp(-DT / glide)
    for r in reps:
        for seg in r['segs']:
            G = window(c(seg), tau)
            for b in range(n):
                w = 0.0
                for t in range(len(G)):
                    s = G[t]
                    out = not np.any(np.isnan(s)) and s[b] - np.min(np.delete(s, b)) > margin
                    w += ((1.0 if out else 0.0) - w) * k
                    fell[r['a'], b] += w > 0.5
                frames[r['a'], b] += len(G)
    ins = np.trace(fell) / np.trace(frames); outs = (fell.sum() - np.trace(fell)) / (frames.sum() - np.trace(frames))
    return ins, outs


if __name__ == '__main__':
    for w, ml, K in itertools.product([(1, 3, 1), (0.5, 3, 1), (0.5, 3, 0.5), (0.5, 4.5, 0.5), (0.4, 3, 0.4), (0.67, 3, 0.67)], [False, True], [0.08, 0.1, 0.12]):
        acc, ok, nt, mean, worst = detection(cost(w, ml), K)
        print(f'weights {w} mean-of-logs {ml} K {K}: {100 * acc:.1f} % of windows, {ok}/{nt} trials, switch {mean:.2f} / {worst:.2f} s', flush=True)
    for tau, margin in itertools.product([0.2, 0.5, 1.0, 1.5, 2.0], [0.05, 0.1, 0.15, 0.2]):
        i, o = guard(cost((0.5, 3, 0.5)), tau, margin)
        print(f'guard window {tau} s margin {margin}: in-activity {100 * i:.1f} %, out-of-activity {100 * o:.1f} %', flush=True)
