#!/usr/bin/python3
"""What a looser stop-at-rest rule would save and cost, from finished runs.

Usage: scripts/economy/rest_rule.py RUNS_DIR [--csv per_case.csv]

Reads every RUNS_DIR/C*.h5 of a campaign (read-only; the confined tests are
skipped) and replays the engine's rule on the recorded kinetic energy
(1 ms samples): a run stops once KE < fraction x KE(0) has held for the
window; f_res and h_res are then the time-weighted means over that window
(as `extract` takes them). For each rule it prints the particle-steps saved
against the recorded runs (steps are proportional to simulated time) and the
change of f_res and h_res against the rule the runs used (the first row;
same trajectory, so a difference is the rule's bias, not seed scatter).
Runs that reached their time limit keep their record under every rule that
does not trigger inside it. docs/economy.md, "Scene economy (c)".
"""
import csv
import glob
import os
import sys

import h5py
import numpy as np

RULES = [(1e-3, 0.2), (1e-3, 0.15), (1e-3, 0.1), (2e-3, 0.2), (3e-3, 0.2), (3e-3, 0.1), (1e-2, 0.2)]
SAMPLE_SLACK_S = 1.5e-3  # the window is counted in 1 ms samples


def stop_window(t, ke, fraction, window):
    below = ke < fraction * ke[0]
    start = None
    for i in range(len(t)):
        if below[i]:
            if start is None:
                start = i
            if t[i] - t[start] >= window - SAMPLE_SLACK_S:
                return start, i
        else:
            start = None
    return None


def mean(t, y, a, b):
    return np.trapz(y[a:b + 1], t[a:b + 1]) / (t[b] - t[a])


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    rows = []
    for fn in sorted(glob.glob(os.path.join(sys.argv[1], 'C*.h5'))):
        with h5py.File(fn, 'r') as f:
            if int(f['config'].attrs.get('confined', 0)):
                continue
            ts = f['time_series']
            t, F = ts['t_s'][:], ts['force_kN_per_m'][:]
            ke, h = ts['kinetic_energy_J'][:], ts['contact_height_m'][:]
            n = int(f['provenance/000/parameters'].attrs['particles'])
            row = dict(id=os.path.basename(fn)[:-3], n=n, t_end=t[-1], rules=[])
            for fraction, window in RULES:
                w = stop_window(t, ke, fraction, window)
                if w is None:
                    row['rules'].append((t[-1], np.nan, np.nan))
                else:
                    a, b = w
                    row['rules'].append((t[b], mean(t, F, a, b), mean(t, h, a, b)))
            rows.append(row)
    total = sum(r['n'] * r['t_end'] for r in rows)
    print('rule | particle-steps saved | f_res change: median, p90, max of |d| | cases > 2 % | > 4.5 % '
          '| h_res: median, max of |d|')
    per_case = []
    for k, (fraction, window) in enumerate(RULES):
        saved = sum(r['n'] * (r['t_end'] - r['rules'][k][0]) for r in rows) / total
        df, dh = [], []
        for r in rows:
            ref, now = r['rules'][0], r['rules'][k]
            if np.isnan(ref[1]) or np.isnan(now[1]):
                continue
            df.append(abs(now[1] / ref[1] - 1))
            dh.append(abs(now[2] / ref[2] - 1))
            per_case.append([r['id'], fraction, window, '%.3f' % now[0], '%.5f' % (now[1] / ref[1] - 1),
                             '%.5f' % (now[2] / ref[2] - 1)])
        df, dh = np.array(df), np.array(dh)
        if df.size == 0:
            print('KE < %g KE0 for %g s | %.1f %% | no run came to rest under both rules' % (
                fraction, window, 100 * saved))
            continue
        print('KE < %g KE0 for %g s | %.1f %% | %.2f, %.2f, %.1f %% | %d | %d | %.2f, %.1f %%' % (
            fraction, window, 100 * saved, 100 * np.median(df), 100 * np.percentile(df, 90), 100 * df.max(),
            (df > 0.02).sum(), (df > 0.045).sum(), 100 * np.median(dh), 100 * dh.max()))
    print('(%d runs; f_res and h_res compared over the %d that came to rest under the first rule)' % (
        len(rows), int(sum(1 for r in rows if not np.isnan(r['rules'][0][1])))))
    if '--csv' in sys.argv:
        with open(sys.argv[sys.argv.index('--csv') + 1], 'w', newline='') as out:
            w = csv.writer(out)
            w.writerow(['id', 'ke_fraction', 'window_s', 'stop_s', 'f_res_change', 'h_res_change'])
            w.writerows(per_case)


if __name__ == '__main__':
    main()
