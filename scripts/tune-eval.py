#!/usr/bin/env python3
"""monoslam tune on the shared motions: defaults vs the suggestion, Sim(3) ATE % of path length."""
import json, subprocess, sys, os
B = 'target/release/monoslam'  # run from the repository: python3 scripts/tune-eval.py [SEEDS]
D = 'out/tune-eval'
os.makedirs(D, exist_ok=True)
json.dump({"width": 752, "height": 480, "fx": 458.654, "fy": 457.296, "cx": 367.215, "cy": 248.375}, open(f'{D}/euroc.json', 'w'))
def ate(r):
    m = json.load(open(r))['metrics']
    return 100 * m['ate_rmse_sim3'] / m['trajectory_length']
seeds = [int(s) for s in (sys.argv[1] if len(sys.argv) > 1 else '1').split(',')]
for m in ['MH01', 'V101', 'V102']:
    for seed in seeds:
        b = f'{D}/{m}-s{seed}'
        # The repository's copy of poses 200–799 of the shared EuRoC paths (tests/data/motions/).
        subprocess.run([B, 'scene', '--trajectory', f'tests/data/motions/{m}-200-800.tum', '--camera', f'{D}/euroc.json', '--seed', str(seed), '--out', b + '.json'], check=True, capture_output=True)
        subprocess.run([B, 'simulate', b + '.json', '--tracks', b + '.txt', '--truth', b + '.tum'], check=True, capture_output=True)
        t = subprocess.run([B, 'tune', b + '.txt', '--config', b + '.json', '--out', b + '.filter.json'], check=True, capture_output=True, text=True)
        sugg = [l for l in t.stdout.splitlines() if l.startswith('suggested')][0]
        run = [B, 'run', b + '.txt', '--config', b + '.json', '--truth', b + '.tum', '--init-from-truth']
        subprocess.run(run + ['--report', b + '.d.json'], check=True, capture_output=True)
        subprocess.run(run + ['--filter', b + '.filter.json', '--report', b + '.s.json'], check=True, capture_output=True)
        print(f'{m} seed {seed}: defaults {ate(b + ".d.json"):.2f} %  suggested {ate(b + ".s.json"):.2f} %  | {sugg}', flush=True)
