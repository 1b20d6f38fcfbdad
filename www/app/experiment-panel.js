// The Experiments panel (index.html #experiments): choose an experiment — build a sweep of one
// parameter, a file shipped in examples/experiments/, or an upload — and see its JSON; check it
// in a Worker (the wasm parser names the key of any error); run it over one Worker per core
// (experiment-runner.js) with progress and Cancel; watch the figures fill in as runs finish
// (experiment-plots.js); download the tidy CSV and the JSON. Its settings go into the page's
// address as `exp=…` and `exp.*` pairs (main.js writes them).

import {
  SHIPPED, SWEEP_PARAMETERS, METRICS, FRAME_COLUMNS, MAX_VALUES, MAX_SEEDS,
  builderDefaults, buildExperiment, ExperimentResults, plural,
} from '../model/experiment.js';
import { ExperimentRunner } from '../worker/experiment-runner.js';
import { ExperimentFiles } from '../model/experiment-files.js';
import { DEFAULT_METRIC, experimentQuery, readExperimentQuery } from '../model/experiment-query.js';
import { ExperimentView } from '../views/experiment-view.js';
import { renderCli, renderSummary, renderFailures, renderProgress } from '../views/experiment-status.js';
import { WorkerClient, Cancelled } from '../worker/worker-client.js';
import { save, readText } from '../views/files.js';
import { $ } from '../views/dom.js';

/** While runs come in, the progress text is redrawn at least this often (ms; the figures'
 * pace is experiment-view.js's). */
const PROGRESS_INTERVAL_MS = 250;

export class ExperimentPanel {
  /** `wasm`: the page's initialised module (for the sweep's statistics: `spread`, `atePercent`); `cores`: Workers to run on;
   * `onChange()`: the settings changed (main.js rewrites the address). */
  constructor({ wasm, cores, onChange }) {
    this.cores = Math.max(1, cores | 0);
    this.wasm = wasm; // the sweep's statistics (spread, atePercent)
    this.scenes = wasm.builtinScenes().map((s) => s.name); // the scenes the builder offers
    $('exp-scene').replaceChildren(...wasm.builtinScenes().map((s) => Object.assign(new Option(s.name, s.name), { title: s.description })));
    this.onChange = onChange;
    this.mode = 'build';
    this.build = builderDefaults();
    this.file = SHIPPED[0].file;
    this.upload = null; // {name, text}
    this.files = new ExperimentFiles(wasm); // the shipped experiments and the files experiments refer to
    this.saved = null; // {name, text}: the experiment last saved with Save JSON
    this.metricKey = DEFAULT_METRIC;
    this.frameColumn = FRAME_COLUMNS[0].key;
    this.framePoint = 0;
    this.current = null; // {text, name, meta, error, checking}
    this.results = null; // ExperimentResults of the current experiment
    this.runner = null;
    this.session = null; // the current (or last) run: {startedAt, endedAt, todo, finished, workers, slots, state, message}
    this.seq = 0; // of the latest refresh (making the text may wait for a fetch)
    this.checkSeq = 0; // of the refresh whose experiment is shown; older checks' replies are dropped
    this.runWhenChecked = false; // Run was clicked while the shown text was being checked
    this.checker = null; // the Worker that checks experiments
    this.started = false; // shown once (the first check waits for it)
    this.view = new ExperimentView(wasm, () => ({
      meta: this.current?.meta, error: this.current?.error, results: this.results, metric: this.metric,
      running: Boolean(this.runner), frameColumn: this.frameColumn, framePoint: this.framePoint, pointLabels: this.pointLabels,
    }));
    this.wire();
    this.showBuild();
  }

  // ---- the set-up -------------------------------------------------------------------------

  wire() {
    const param = $('exp-param');
    for (const p of SWEEP_PARAMETERS) param.append(new Option(`${p.label} — ${p.path}`, p.path));
    for (const s of SHIPPED) $('exp-file').append(new Option(`${s.file}: ${s.title}`, s.file));
    for (const m of METRICS) $('exp-metric').append(new Option(m.label, m.key));
    for (const c of FRAME_COLUMNS) $('exp-frame-column').append(new Option(c.label, c.key));
    $('exp-values').max = String(MAX_VALUES);
    $('exp-seeds').max = String(MAX_SEEDS);
    for (const radio of document.querySelectorAll('input[name=exp-mode]')) {
      radio.addEventListener('change', () => radio.checked && this.setMode(radio.value));
    }
    param.addEventListener('change', () => {
      this.build = { ...builderDefaults(param.value, this.build.scene), seeds: this.build.seeds };
      this.showBuild();
      this.refresh();
    });
    for (const id of ['exp-scene', 'exp-from', 'exp-to', 'exp-values', 'exp-spacing', 'exp-seeds']) {
      $(id).addEventListener('change', () => {
        this.build = this.readBuild();
        this.refresh();
      });
    }
    $('exp-file').addEventListener('change', () => {
      this.file = $('exp-file').value;
      this.refresh();
    });
    $('exp-upload').addEventListener('change', () => this.onUpload());
    $('exp-upload-files').addEventListener('change', () => this.onUploadFiles());
    $('exp-run').addEventListener('click', () => this.run());
    $('exp-cancel').addEventListener('click', () => this.runner?.cancel());
    $('exp-clear').addEventListener('click', () => {
      if (this.runner || !this.current?.meta) return;
      this.newResults();
    });
    $('exp-metric').addEventListener('change', () => {
      this.metricKey = $('exp-metric').value;
      this.view.invalidate();
      this.draw(true);
      this.onChange();
    });
    $('exp-frame-column').addEventListener('change', () => {
      this.frameColumn = $('exp-frame-column').value;
      this.view.drawFrames();
    });
    $('exp-frame-point').addEventListener('change', () => {
      this.framePoint = Number($('exp-frame-point').value);
      this.view.drawFrames();
    });
    $('exp-dl-csv').addEventListener('click', () => this.downloadCsv(false));
    $('exp-dl-partial').addEventListener('click', () => this.downloadCsv(true));
    $('exp-dl-json').addEventListener('click', () => {
      const c = this.current;
      if (!c?.text) return;
      save(c.name, c.text, 'application/json');
      this.saved = { name: c.name, text: c.text }; // what the command line now reads
      this.showCli();
    });
  }

  /** The builder's inputs as settings (numbers; NaN where a box is empty or not a number). */
  readBuild() {
    const num = (id) => (String($(id).value).trim() === '' ? NaN : Number($(id).value));
    return {
      scene: $('exp-scene').value,
      param: $('exp-param').value,
      from: num('exp-from'),
      to: num('exp-to'),
      values: num('exp-values'),
      spacing: $('exp-spacing').value,
      seeds: num('exp-seeds'),
    };
  }

  /** Puts the builder's settings into its inputs. */
  showBuild() {
    const b = this.build;
    const p = SWEEP_PARAMETERS.find((q) => q.path === b.param);
    $('exp-scene').value = b.scene;
    $('exp-param').value = b.param;
    $('exp-from').value = String(b.from);
    $('exp-to').value = String(b.to);
    $('exp-values').value = String(b.values);
    $('exp-spacing').value = b.spacing;
    $('exp-seeds').value = String(b.seeds);
    $('exp-unit-from').textContent = p.unit;
    $('exp-unit-to').textContent = p.unit;
    $('exp-spacing').querySelector('option[value=log]').disabled = !p.positive && !(b.from > 0 && b.to > 0);
    $('exp-param-hint').textContent = `sets ${p.path.split(',').join(' and ')} in each run's scene file`
      + `${p.path.includes('filter.') ? ' (the filter section)' : ''}; the other parameters are the ${b.scene}'s`;
  }

  setMode(mode) {
    this.mode = mode;
    for (const m of ['build', 'file', 'upload']) $(`exp-mode-${m}`).checked = m === mode;
    $('exp-build').hidden = mode !== 'build';
    $('exp-file-box').hidden = mode !== 'file';
    $('exp-upload-box').hidden = mode !== 'upload';
    this.refresh();
  }

  async onUpload() {
    const input = $('exp-upload');
    const file = input.files[0];
    if (!file) return;
    input.value = '';
    const msg = $('exp-upload-msg');
    msg.className = 'msg';
    msg.textContent = `reading ${file.name}…`;
    try {
      this.upload = { name: file.name, text: await readText(file, 'experiment') };
      msg.textContent = `${file.name}: ${file.size.toLocaleString('en')} bytes read`;
      msg.className = 'msg ok';
    } catch (e) {
      this.upload = { name: file.name, text: null, error: e.message };
      msg.textContent = e.message;
      msg.className = 'msg error';
    }
    this.refresh();
  }

  /** Reads the files an uploaded experiment refers to (scenes, tracks, configs), by name. */
  async onUploadFiles() {
    const input = $('exp-upload-files');
    const files = [...input.files];
    input.value = '';
    const msg = $('exp-upload-files-msg');
    msg.className = 'msg';
    msg.textContent = `reading ${plural(files.length, 'file')}…`;
    const errors = [];
    for (const f of files) {
      try {
        this.files.uploads.set(f.name, await readText(f, f.name));
      } catch (e) {
        errors.push(e.message);
      }
    }
    const names = [...this.files.uploads.keys()];
    msg.textContent = errors.length ? errors.join('; ') : `${plural(names.length, 'file')} given: ${names.join(', ')}`;
    msg.className = errors.length ? 'msg error' : 'msg ok';
    this.refresh();
  }

  /** The Worker that checks experiments (made again if it is gone). */
  checkerClient() {
    if (!this.checker || this.checker.dead) this.checker = new WorkerClient();
    return this.checker;
  }

  /**
   * Makes the experiment of the current settings, shows its JSON and checks it in a Worker. The
   * same text as the one shown is not checked again (a change event from a box left without a
   * new value keeps the results).
   */
  async refresh() {
    if (this.runner) return; // the set-up is locked while it runs
    this.onChange();
    if (!this.started) return; // nothing is checked (no Worker made) before the panel is shown
    const seq = ++this.seq;
    let text = null;
    let name = 'experiment.json';
    let files = {};
    try {
      if (this.mode === 'build') {
        const built = buildExperiment(this.build, this.scenes);
        this.showBuild();
        text = built.text;
        name = `${built.spec.name}.json`;
      } else if (this.mode === 'file') {
        name = this.file;
        if (!this.files.isFetched(name)) {
          this.checkSeq = seq;
          this.setCurrent({ text: null, name, meta: null, error: null, checking: true });
        }
        text = await this.files.shipped(this.file);
      } else {
        if (!this.upload) {
          this.checkSeq = seq;
          this.setCurrent({ text: null, name, meta: null, error: null, hint: 'choose an experiment file to upload' });
          return;
        }
        name = this.upload.name;
        if (this.upload.error) throw new Error(this.upload.error);
        text = this.upload.text;
      }
      if (this.mode !== 'build') files = await this.files.filesFor(text, name, this.mode === 'file');
    } catch (e) {
      if (seq === this.seq) {
        this.checkSeq = seq;
        this.setCurrent({ text, name, meta: null, error: e.message });
      }
      return;
    }
    if (seq !== this.seq) return;
    const c = this.current;
    const filesKey = Object.keys(files).join('\n');
    if (c && c.text === text && c.name === name && c.filesKey === filesKey && (c.meta || c.checking || c.checked)) return;
    this.checkSeq = seq; // a check under way for an older text is dropped when it replies
    this.setCurrent({ text, name, files, filesKey, meta: null, error: null, checking: true });
    try {
      const reply = await this.checkerClient().request('experiment', { json: text, files });
      if (seq !== this.checkSeq) return;
      const { ok, id, memory, ...meta } = reply;
      this.setCurrent({ text, name, files, filesKey, meta, error: null });
      if (this.runWhenChecked) this.run();
    } catch (e) {
      if (seq !== this.checkSeq || e instanceof Cancelled) return;
      this.setCurrent({ text, name, files, filesKey, meta: null, error: `${name}: ${e.message}`, checked: true });
    } finally {
      if (seq === this.checkSeq) this.runWhenChecked = false;
    }
  }

  /** Shows an experiment (its JSON, its summary or its error) with no results yet. */
  setCurrent(current) {
    this.current = current;
    $('exp-json').textContent = current.text ?? '';
    $('exp-json').dataset.name = current.name;
    const error = $('exp-error');
    error.textContent = current.error ?? '';
    error.hidden = !current.error;
    this.showCli();
    this.showSummary();
    this.newResults();
  }

  /** The command line beside Save JSON: "saved as …" only once this very text was saved (a
   * shipped file is on disk already); before, what saving it gives. Its data-saved says which. */
  showCli() {
    renderCli(this);
  }

  showSummary() {
    renderSummary(this.current, this.cores);
  }

  // ---- results and figures ------------------------------------------------------------------

  /** Empty results for the current experiment, and figures to match. */
  newResults() {
    const meta = this.current?.meta;
    $('exp-dl-msg').textContent = '';
    this.results = meta ? new ExperimentResults(meta, this.wasm) : null;
    this.session = null;
    this.framePoint = 0;
    this.pointLabels = meta ? pointLabels(meta) : [];
    const pointSelect = $('exp-frame-point');
    pointSelect.replaceChildren(...this.pointLabels.map((l, i) => new Option(l, String(i))));
    $('exp-frames').hidden = !meta;
    this.renderFailures();
    this.showProgress();
    this.view.invalidate();
    this.draw(true);
    this.updateButtons();
  }

  get metric() {
    return METRICS.find((m) => m.key === this.metricKey) ?? METRICS[0];
  }

  show() {
    this.view.visible = true;
    if (!this.started) {
      this.started = true;
      this.refresh();
    }
    this.draw(true);
  }

  hide() {
    this.view.visible = false;
  }

  resize() {
    this.view.invalidate();
    if (this.view.visible) this.draw(true);
  }

  /** Redraws the figures now, or soon. */
  draw(now = false) {
    this.view.draw(now);
  }

  renderFailures() {
    renderFailures(this.results);
  }

  // ---- running ------------------------------------------------------------------------------

  run() {
    const c = this.current;
    if (c?.checking) this.runWhenChecked = true; // Run clicked as the last edit is checked
    if (this.runner || !c?.meta) return;
    if (this.results.complete) this.newResults();
    const results = this.results;
    const indices = results.remaining();
    results.failures.clear();
    this.renderFailures();
    const workers = Math.max(1, Math.min(this.cores, indices.length));
    const session = { startedAt: performance.now(), endedAt: null, todo: indices.length, finished: 0, workers, slots: new Set(), state: 'running', message: null };
    this.session = session;
    this.runner = new ExperimentRunner(c.text, indices, {
      files: c.files,
      workers,
      onResult: (reply, slot) => {
        results.add(reply);
        session.finished += 1;
        session.slots.add(slot);
        this.showProgress();
        this.draw();
      },
      onFailure: (index, label, message) => {
        results.fail(index, label ?? `run ${index}`, message);
        session.finished += 1;
        this.renderFailures();
        this.showProgress();
      },
      onEnd: (state, message) => {
        session.state = state;
        session.message = message ?? null;
        session.endedAt = performance.now();
        this.runner = null;
        clearInterval(this.ticker);
        $('exp-setup').disabled = false;
        this.showProgress();
        this.updateButtons();
        this.draw(true);
      },
    });
    $('exp-setup').disabled = true;
    this.ticker = setInterval(() => this.showProgress(), PROGRESS_INTERVAL_MS);
    this.showProgress();
    this.updateButtons();
    this.runner.start();
  }

  /** The progress box: runs done of the total, elapsed, the time left; data attributes for
   * tests (state, done, total, workers, slots, failed). */
  showProgress() {
    renderProgress(this.session, this.results, this.runner?.alive);
  }

  updateButtons() {
    const r = this.results;
    const running = Boolean(this.runner);
    const run = $('exp-run');
    run.disabled = running || !(r || this.current?.checking);
    const left = r ? r.meta.runCount - r.done : 0;
    run.textContent = running ? 'Running…' : r && r.done > 0 && left > 0 ? `Resume (${plural(left, 'run')} left)` : r?.complete ? 'Run again' : 'Run';
    $('exp-clear').disabled = running || !r || r.done === 0;
    $('exp-dl-json').disabled = !this.current?.text;
    $('exp-dl-csv').disabled = !r?.complete;
    $('exp-dl-partial').disabled = !r || r.done === 0 || r.complete;
    $('exp-dl-partial').textContent = r && r.done > 0 && !r.complete ? `runs finished so far (partial CSV: ${r.done} of ${r.meta.runCount})` : 'runs finished so far (partial CSV)';
  }

  downloadCsv(partial) {
    const r = this.results;
    if (!r || r.done === 0 || (!partial && !r.complete)) return;
    const name = partial ? `${r.meta.name}-summary-partial-${r.done}-of-${r.meta.runCount}.csv` : `${r.meta.name}-summary.csv`;
    save(name, r.csv(), 'text/csv');
    $('exp-dl-msg').textContent = partial ? `${name}: the ${r.done} runs finished so far, in run order (partial)` : `${name}: all ${r.done} runs, as monoslam sweep writes summary.csv`;
  }

  // ---- the address --------------------------------------------------------------------------

  /** The panel's pairs for the address (experiment-query.js). */
  query() {
    return experimentQuery(this);
  }

  /** Applies an address's pairs (`exp`, and params.js `fromQuery`'s `experiment`); returns the
   * problems found, as texts, for the page's notice. */
  applyQuery(exp, fields) {
    const read = readExperimentQuery(exp, fields, this.scenes);
    if (read.metricKey !== undefined) this.metricKey = read.metricKey;
    $('exp-metric').value = this.metricKey;
    if (read.build) {
      this.build = read.build;
      this.showBuild();
    }
    if (read.file) {
      this.file = read.file;
      $('exp-file').value = read.file;
    }
    this.setMode(read.mode);
    return read.errors;
  }
}

/** "noise.pixel_std=0.5" for each point ("the only point" with no parameters). */
function pointLabels(meta) {
  if (!meta.points) return Array.from({ length: meta.pointCount }, (_, i) => `point ${i}`);
  if (meta.parameters.length === 0) return ['the only point'];
  return meta.pointTexts.map((t) => meta.parameters.map((k, i) => `${k}=${t[i]}`).join(', '));
}
