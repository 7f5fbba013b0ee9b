#!/usr/bin/python3
"""Steps ratio and CPU ns per particle-step of a finished campaign folder.

Usage: scripts/economy/steps_ratio.py RUNS_DIR > per_case.csv
Reads every RUNS_DIR/C*.h5 (read-only): provenance steps, particles,
simulated_s, run_wall_s; config end_time_s, dt_s. Prints one CSV row per case
(steps run / upper-bound steps = end_time_s / dt_s) and, on stderr, the
particle-weighted steps ratio sum(steps x particles) / sum(upper bound x
particles) and ns per particle-step = sum(run_wall_s) / sum(steps x particles)
(docs/performance.md, "Campaign wall times").
"""
import h5py, glob, os, csv, sys
rows=[]
for fn in sorted(glob.glob(os.path.join(sys.argv[1], 'C*.h5'))):
    f=h5py.File(fn,'r'); c=f['config'].attrs; p=f['provenance/000/parameters'].attrs
    g=lambda a,k: a[k].item() if hasattr(a[k],'item') else a[k]
    end=g(c,'end_time_s'); dt=g(c,'dt_s'); sim=g(p,'simulated_s'); steps=g(p,'steps'); n=g(p,'particles')
    rows.append(dict(id=os.path.basename(fn)[:-3], stop=f.attrs['stop_reason'], L=g(c,'L_m'), u0=g(c,'u0_m_per_s'),
        end=end, sim=sim, steps=steps, ub=end/dt, n=n, wall=g(p,'wall_s'), runwall=g(p,'run_wall_s'), ns=g(p,'ns_per_particle_step')))
w=csv.writer(sys.stdout)
w.writerow(['id','stop','L','u0','end_s','sim_s','steps','ub_steps','ratio','particles','wall_s','ns'])
for r in rows: w.writerow([r['id'],r['stop'],r['L'],r['u0'],'%.3f'%r['end'],'%.3f'%r['sim'],r['steps'],'%.0f'%r['ub'],'%.3f'%(r['steps']/r['ub']),r['n'],'%.2f'%r['wall'],'%.1f'%r['ns']])
tot_ps=sum(r['steps']*r['n'] for r in rows); ub_ps=sum(r['ub']*r['n'] for r in rows)
print('# sum actual particle-steps %.4g, sum upper-bound particle-steps %.4g, ratio %.3f'%(tot_ps,ub_ps,tot_ps/ub_ps), file=sys.stderr)
print('# sum run_wall %.1f s, sum wall %.1f s; wall-weighted ns/particle-step (run_wall/actual ps) %.1f'%(sum(r['runwall'] for r in rows),sum(r['wall'] for r in rows),1e9*sum(r['runwall'] for r in rows)/tot_ps), file=sys.stderr)
import statistics
print('# at rest: %d, time limit: %d'%(sum(r['stop']=='at rest' for r in rows), sum(r['stop']!='at rest' for r in rows)), file=sys.stderr)
print('# sim/end ratio: min %.3f median %.3f max %.3f'%(min(r['sim']/r['end'] for r in rows),statistics.median(r['sim']/r['end'] for r in rows),max(r['sim']/r['end'] for r in rows)), file=sys.stderr)
