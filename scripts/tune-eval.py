#!/usr/bin/env python3
"""monoslam tune on the shared motions: the config's filter vs the suggestion, Sim(3) ATE % of path.

Run from the repository after `cargo build --release`: python3 scripts/tune-eval.py [SEEDS] [CASES]
(SEEDS e.g. 1,2; CASES of: defaults, noise2px, accel1). Each case is a config given to `tune`:
  defaults  the filter's defaults, tracks with σ = 1 px noise;
  noise2px  tracks with σ = 2 px noise, the config saying `pixel_std` 1 px;
  accel1    σ = 1 px, the config's process noise too small (σ_a = σ_α = 1).
"""
import json, subprocess, sys, os
B = 'target/release/monoslam'
D = 'out/tune-eval'
os.makedirs(D, exist_ok=True)
json.dump({"width": 752, "height": 480, "fx": 458.654, "fy": 457.296, "cx": 367.215, "cy": 248.375}, open(f'{D}/euroc.json', 'w'))
CASES = {
    'defaults': (1.0, None),
    'noise2px': (2.0, {"pixel_std": 1.0}),
    'accel1': (1.0, {"linear_accel_std": 1.0, "angular_accel_std": 1.0}),
}
def ate(r):
    m = json.load(open(r))['metrics']
    return 100 * m['ate_rmse_sim3'] / m['trajectory_length']
def sh(*args):
    return subprocess.run([B, *args], check=True, capture_output=True, text=True).stdout
seeds = [int(s) for s in (sys.argv[1] if len(sys.argv) > 1 else '1').split(',')]
cases = (sys.argv[2] if len(sys.argv) > 2 else ','.join(CASES)).split(',')
for case in cases:
    sigma, filt = CASES[case]
    for m in ['MH01', 'V101', 'V102']:
        for seed in seeds:
            b = f'{D}/{m}-s{seed}-{case}'
            # The repository's copy of poses 200–799 of the shared EuRoC paths (tests/data/motions/).
            sh('scene', '--trajectory', f'tests/data/motions/{m}-200-800.tum', '--camera', f'{D}/euroc.json', '--seed', str(seed), '--out', b + '.json')
            scene = json.load(open(b + '.json'))
            scene['noise']['pixel_std'] = sigma
            if filt:
                scene['filter'] = filt
            json.dump(scene, open(b + '.json', 'w'))
            sh('simulate', b + '.json', '--tracks', b + '.txt', '--truth', b + '.tum')
            sugg = [l for l in sh('tune', b + '.txt', '--config', b + '.json', '--out', b + '.filter.json').splitlines() if l.startswith('suggested')][0]
            run = ['run', b + '.txt', '--config', b + '.json', '--truth', b + '.tum', '--init-from-truth']
            sh(*run, '--report', b + '.c.json')
            sh(*run, '--filter', b + '.filter.json', '--report', b + '.s.json')
            print(f'{case} {m} seed {seed}: config {ate(b + ".c.json"):.2f} %  suggested {ate(b + ".s.json"):.2f} %  | {sugg}', flush=True)
