// The harness of the Node test scripts (tests/wasm-builds.test.mjs, tests/browser/*.test.mjs through
// tests/browser/suite.mjs):
// each case prints `ok name (detail)` or `FAIL name: why` and leaves true or false in `results`,
// which the script sums into its last line, "N passed, M failed".

/** `{results, check}`: `check(name, fn)` runs `fn` (its return value, if any, is the detail).
 * ONLY=regex runs only the cases whose name matches (each case of the browser suites sets up its own
 * pages, so any one runs alone); TIMES=1 prints each case's seconds. */
export function checker() {
  const results = [];
  async function check(name, fn) {
    if (process.env.ONLY && !new RegExp(process.env.ONLY).test(name)) return;
    const t0 = Date.now();
    try {
      const detail = await fn();
      if (process.env.TIMES) console.log(`  ${((Date.now() - t0) / 1000).toFixed(1)} s`);
      results.push(true);
      console.log(`ok ${name}${detail ? ` (${detail})` : ''}`);
    } catch (e) {
      results.push(false);
      console.log(`FAIL ${name}: ${e.message.split('\n')[0]}`);
    }
  }
  return { results, check };
}

export function assert(condition, message) {
  if (!condition) throw new Error(message);
}
