#!/usr/bin/python3
# Paper-preset campaign CPU estimate from `campaign --plan --preset paper` rows and the quick stop times.
# Usage: impactfit campaign data/campaigns/paper80.csv --plan --preset paper > plan_paper.txt
#        scripts/economy/steps_ratio.py QUICK_RUNS > quick_index.csv
#        scripts/economy/paper_estimate.py plan_paper.txt quick_index.csv [NS_PER_PARTICLE_STEP]
# Method A: upper bound x the quick campaign's measured steps ratio (0.418).
# Method B: per case, simulated time = min(paper time limit, quick stop time + 0.1 s) (paper's at-rest
#           window is 0.2 s against quick's 0.1 s), steps = that / paper dt; checked on T01 (quick 1.687 s
#           -> 1.787 s predicted; the paper run stopped at 1.90 s).
import sys, csv
plan = {}
for line in open(sys.argv[1]):
    p = line.split()
    if p and p[0].startswith('C') and len(p) == 8:  # id tag L_sim_m particles dt_s t_limit_s steps_ub part_steps_ub
        plan[p[0]] = dict(n=float(p[3]), dt=float(p[4]), tl=float(p[5]), ub=float(p[7]))
quick = {r['id']: r for r in csv.DictReader(open(sys.argv[2]))}
ns = float(sys.argv[3]) if len(sys.argv) > 3 else 107
ub = sum(v['ub'] for v in plan.values())
b = 0
for cid, v in plan.items():
    ts = min(v['tl'], float(quick[cid]['sim_s']) + 0.1)
    b += v['n'] * ts / v['dt']
print(f'cases {len(plan)}; upper bound {ub:.4e} particle-steps -> {ub*ns*1e-9/60:.1f} CPU min at {ns} ns')
print(f'A: x 0.418 -> {0.418*ub:.4e} -> {0.418*ub*ns*1e-9/60:.1f} CPU min')
print(f'B: quick stop times + 0.1 s -> {b:.4e} (ratio {b/ub:.3f}) -> {b*ns*1e-9/60:.1f} CPU min')
