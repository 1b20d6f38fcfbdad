// The Experiments panel's texts of where things stand (index.html): the command line that runs
// the experiment the same, its summary (points × seeds = runs, workers), the progress of a run
// and the runs that failed. Each renders into its box from the state it is given.

import { plural, duration } from '../model/experiment.js';
import { $ } from './dom.js';

/** The command line that runs the current experiment (`current`: the panel's; `saved`: the one
 * last saved with Save JSON; `mode`: build, file or upload). */
export function renderCli({ current, saved: last, mode }) {
  const meta = current?.meta;
  const cli = $('exp-cli');
  cli.replaceChildren();
  const code = document.createElement('code');
  const saved = Boolean(last && last.name === current?.name && last.text === current?.text);
  cli.dataset.saved = String(saved);
  if (meta && mode === 'file') {
    code.textContent = `monoslam sweep examples/experiments/${current.name} --out out/${meta.name}`;
    cli.append('the command line runs it the same: ', code);
  } else if (meta) {
    code.textContent = `monoslam sweep ${current.name} --out out/${meta.name}`;
    cli.append(saved ? `saved as ${current.name}; it runs the same from the command line: ` : 'with Save JSON, it runs the same from the command line: ', code);
  } else if (current?.error && mode === 'file' && current.text) {
    code.textContent = `monoslam sweep examples/experiments/${current.name} --out out/${current.name.replace(/\.json$/, '')}`;
    cli.append('the command line reads its files: ', code);
  }
}

/** The summary of the current experiment `c`: its name, description, points × seeds = runs on
 * how many of `cores` Workers; dimmed while a new text is checked. */
export function renderSummary(c, cores) {
  const box = $('exp-summary');
  const parts = [];
  box.classList.toggle('stale', Boolean(c.checking));
  box.dataset.state = c.meta ? 'ready' : c.checking ? 'checking' : c.error ? 'error' : 'none';
  // While a new text is checked (a few ms), the last summary stays, dimmed, so that nothing
  // below it (the Run button) moves under the pointer.
  if (c.checking && box.childNodes.length > 0) return;
  if (c.meta) {
    const m = c.meta;
    const name = document.createElement('span');
    name.className = 'name';
    name.textContent = m.name;
    parts.push(name, document.createTextNode(m.description ? ` — ${m.description}` : ''), document.createElement('br'));
    const runs = document.createElement('span');
    runs.className = 'runs';
    const params = m.parameters.length ? m.parameters.join(' × ') : 'no parameter';
    runs.textContent = `${plural(m.pointCount, 'point')} (${params}) × ${plural(m.seeds, 'seed')} = ${plural(m.runCount, 'run')}; `
      + `${plural(Math.min(cores, m.runCount), 'worker')} (${plural(cores, 'core')})`;
    parts.push(runs);
    box.dataset.runs = String(m.runCount);
  } else {
    const t = document.createElement('span');
    t.className = 'muted';
    t.textContent = c.checking ? 'checking the experiment…' : c.hint ?? '';
    parts.push(t);
    box.dataset.runs = '0';
  }
  box.replaceChildren(...parts);
}

/** The runs of `results` that failed, in order (the first 100). */
export function renderFailures(results) {
  const box = $('exp-failures');
  const failures = results ? [...results.failures.entries()].sort((a, b) => a[0] - b[0]) : [];
  box.hidden = failures.length === 0;
  box.dataset.count = String(failures.length);
  box.replaceChildren(...failures.slice(0, 100).map(([index, f]) => {
    const p = document.createElement('p');
    p.textContent = `run ${index} (${f.label}) failed: ${f.message}`;
    return p;
  }), ...(failures.length > 100 ? [Object.assign(document.createElement('p'), { textContent: `… and ${failures.length - 100} more` })] : []));
}

/** The progress of the run `s` (the panel's session) with `r` (its ExperimentResults); `alive`:
 * the runner's live Workers, while it runs. */
export function renderProgress(s, r, alive) {
  const box = $('exp-progress');
  if (!s || !r) {
    box.hidden = true;
    box.dataset.state = 'idle';
    return;
  }
  box.hidden = false;
  const total = r.meta.runCount;
  const failed = r.failures.size;
  const now = s.endedAt ?? performance.now();
  const elapsed = (now - s.startedAt) / 1000;
  const d = box.dataset;
  d.state = s.state;
  d.done = String(r.done);
  d.total = String(total);
  d.workers = String(alive ?? s.workers);
  d.slots = String(s.slots.size);
  d.failed = String(failed);
  const bar = $('exp-progress-bar');
  bar.max = total;
  bar.value = r.done;
  const fails = failed ? ` · ${failed} failed` : '';
  const w = plural(s.workers, 'worker');
  let text;
  if (s.state === 'running') {
    const left = s.finished > 0 ? `about ${duration((elapsed / s.finished) * (s.todo - s.finished))} left` : 'estimating the time left…';
    text = `running: ${r.done} of ${total} runs${fails} · ${w} · ${duration(elapsed)} elapsed · ${left}`;
  } else if (s.state === 'done') {
    const perRun = s.finished ? ` (${duration(elapsed / s.finished * s.workers)} per run and worker)` : '';
    text = r.complete
      ? `done: ${plural(total, 'run')} in ${duration(elapsed)} on ${w}${perRun}`
      : `finished with ${r.done} of ${total} runs${fails}: the CSV of the runs that finished is offered as partial; Run retries the rest`;
  } else if (s.state === 'cancelled') {
    text = `cancelled after ${duration(elapsed)}: ${r.done} of ${total} runs finished${fails}; Resume runs the ${total - r.done} left`;
  } else {
    text = `stopped: ${s.message}`;
  }
  $('exp-progress-label').textContent = text;
  $('exp-cancel').hidden = s.state !== 'running';
}
