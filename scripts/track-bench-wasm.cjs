// Times the wasm Tracker in Node on grey 640x480 frames, as benches/track.rs does natively: a
// fresh tracker per pass over the frames, 20 passes after 3 of warm-up; prints the median and the
// best per frame. For the tracker table of docs/tracker.md (a measurement, not a test):
//
//   wasm-pack build --release --target nodejs --out-dir /tmp/pkg-node --no-pack   # wasm-opt on PATH
//   python3 scripts/track-compare.py data/s3/frames tests/golden/s3-track-frames0-11.txt \
//       --frames-count 12 --write-gray /tmp/s3gray.bin
//   node scripts/track-bench-wasm.cjs /tmp/pkg-node/monoslam.js /tmp/s3gray.bin
const [pkg, rawPath, w = '640', h = '480'] = process.argv.slice(2);
const { Tracker } = require(pkg);
const raw = require('fs').readFileSync(rawPath);
const size = Number(w) * Number(h), n = Math.floor(raw.length / size);
const frames = Array.from({ length: n }, (_, k) => new Uint8Array(raw.buffer, raw.byteOffset + k * size, size));
function pass() {
  const t = new Tracker(null, Number(w), Number(h));
  let c = 0;
  for (const f of frames) c += t.track(f).ids.length;
  t.free();
  return c;
}
for (let i = 0; i < 3; i++) pass();
const times = [];
for (let i = 0; i < 20; i++) {
  const t0 = performance.now();
  pass();
  times.push(performance.now() - t0);
}
times.sort((a, b) => a - b);
const med = times[10] / n, best = times[0] / n;
console.log(`wasm Tracker, ${n} frames of ${w}x${h}: median ${med.toFixed(2)} ms per frame ` +
  `(${(1000 / med).toFixed(0)} frames/s), best ${best.toFixed(2)} ms`);
