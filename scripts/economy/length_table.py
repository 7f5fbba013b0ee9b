#!/usr/bin/python3
# Usage: scripts/economy/length_table.py RUNS_DIR           (the folder of run_length.sh)
#        scripts/economy/length_table.py --width RUNS_DIR   (the folder of run_width.sh)
# Effective-length (or channel-width) study: per (case, L) (or per (case, width factor)) mean +- sd
# over seeds of f_res, f_max, impulse over a common window, and CPU user time; then economy vs full
# differences with their standard errors. The "full" scene is the longest L (the widest channel).
import h5py, json, glob, os, re, statistics as st, sys, collections, math
width = sys.argv[1] == '--width'
folder = sys.argv[2] if width else sys.argv[1]
var = 'width factor' if width else 'L'
runs = collections.defaultdict(list)
for fn in sorted(glob.glob(os.path.join(folder, '*.json'))):
    name = fn.split('/')[-1][:-5]
    if width:
        m = re.match(r'h(\S+?)_a(\S+?)_u(\S+?)_L\S+?_w(\S+?)_s(\d+)()$', name)
    else:
        m = re.match(r'h(\S+?)_a(\S+?)_u(\S+?)_L(\S+?)_s(\d+)(_norest)?$', name)
    if not m: continue
    j = json.load(open(fn))
    f = h5py.File(fn[:-5] + '.h5', 'r')
    t = f['time_series/t_s'][:]; F = f['time_series/force_kN_per_m'][:]
    user = float(re.search(r'User time \(seconds\): (\S+)', open(fn[:-5] + '.time').read()).group(1))
    key = (m.group(1), m.group(2), m.group(3), m.group(6) or '')
    runs[key].append(dict(L=float(m.group(4)), seed=int(m.group(5)), fres=j['f_res_kN_per_m'], fmax=j['f_max_kN_per_m'],
                          t=t, F=F, tend=t[-1], user=user, n=j['particles'], stop=j['stop_reason'], steps=j['steps'], ns=j['ns_per_particle_step']))
def impulse(r, tc):
    t, F = r['t'], r['F']; k = t <= tc + 1e-12
    tt, ff = t[k], F[k]
    return float(sum(0.5 * (ff[i] + ff[i - 1]) * (tt[i] - tt[i - 1]) for i in range(1, len(tt))))
for key, rs in sorted(runs.items()):
    byL = collections.defaultdict(list)
    for r in rs: byL[r['L']].append(r)
    tc = math.floor(min(r['tend'] for r in rs) * 10) / 10
    print(f'== h0 {key[0]} alpha0 {key[1]} u0 {key[2]} {key[3]}: impulse window [0, {tc} s]')
    stats = {}
    for L, rr in sorted(byL.items()):
        for r in rr: r['imp'] = impulse(r, tc)
        def ms(k):
            v = [r[k] for r in rr]; return st.mean(v), (st.stdev(v) if len(v) > 1 else float('nan')), len(v)
        stats[L] = {k: ms(k) for k in ('fres', 'fmax', 'imp', 'user', 'n', 'tend')}
        s = stats[L]
        print(f'  {var} {L:6.1f}: seeds {sorted(r["seed"] for r in rr)} particles {s["n"][0]:.0f}  stop {[round(r["tend"],2) for r in rr]} {set(r["stop"] for r in rr)}')
        print(f'     f_res {s["fres"][0]:7.1f} +- {s["fres"][1]:5.1f}   f_max {s["fmax"][0]:7.1f} +- {s["fmax"][1]:6.1f}   impulse {s["imp"][0]:7.1f} +- {s["imp"][1]:5.1f}   cpu {s["user"][0]:6.2f} s')
        print('     per seed f_res', [round(r['fres'],1) for r in sorted(rr,key=lambda r:r['seed'])], 'f_max', [round(r['fmax']) for r in sorted(rr,key=lambda r:r['seed'])], 'imp', [round(r['imp'],1) for r in sorted(rr,key=lambda r:r['seed'])])
    Lf = max(stats)
    for L in sorted(stats):
        if L == Lf: continue
        out = []
        for k in ('fres', 'fmax', 'imp'):
            a, sa, na = stats[L][k]; b, sb, nb = stats[Lf][k]
            se = math.sqrt(sa**2 / na + sb**2 / nb) if na > 1 and nb > 1 else float('nan')
            out.append(f'{k} {100*(a/b-1):+6.1f} % (SE {100*se/b:4.1f} %, seed sd {100*sb/b:4.1f} %)')
        print(f'  {var} {L} vs {Lf}: ' + '; '.join(out) + f'; cpu saving {100*(1-stats[L]["user"][0]/stats[Lf]["user"][0]):.0f} %')

# Markdown rows: each cut length against the longest of its group.
print(f'\n| h0, u0 | {var} full -> economy | seeds | grains full / cut | CPU s full / cut (saving) | f_res full / cut kN/m | f_res diff ± SE (seed sd) | f_max diff ± SE | impulse [0, t_c] diff ± SE (seed sd) |')
print('|---|---|---|---|---|---|---|---|---|')
for key, rs in sorted(runs.items()):
    if key[3]: continue
    byL = collections.defaultdict(list)
    for r in rs: byL[r['L']].append(r)
    tc = math.floor(min(r['tend'] for r in rs) * 10) / 10
    st_ = {}
    for L, rr in byL.items():
        for r in rr: r['imp'] = impulse(r, tc)
        st_[L] = {k: (st.mean([r[k] for r in rr]), st.stdev([r[k] for r in rr]) if len(rr) > 1 else float('nan'), len(rr)) for k in ('fres','fmax','imp','user','n')}
    Lf = max(st_)
    for L in sorted(st_, reverse=True):
        if L == Lf: continue
        def d(k):
            a, sa, na = st_[L][k]; b, sb, nb = st_[Lf][k]
            se = math.sqrt(sa**2/na + sb**2/nb)
            return 100*(a/b-1), 100*se/b, 100*sb/b
        fr, fm, im = d('fres'), d('fmax'), d('imp')
        uf, uc = st_[Lf]['user'][0], st_[L]['user'][0]
        print(f'| {key[0]}, {key[2]} | {Lf:g} -> {L:g} | {st_[Lf]["fres"][2]} / {st_[L]["fres"][2]} | {st_[Lf]["n"][0]:.0f} / {st_[L]["n"][0]:.0f} | {uf:.1f} / {uc:.1f} ({100*(1-uc/uf):.0f} %) | {st_[Lf]["fres"][0]:.0f} / {st_[L]["fres"][0]:.0f} | {fr[0]:+.1f} ± {fr[1]:.1f} % ({fr[2]:.0f} %) | {fm[0]:+.1f} ± {fm[1]:.1f} % | {im[0]:+.1f} ± {im[1]:.1f} % ({im[2]:.0f} %), t_c {tc} s |')
