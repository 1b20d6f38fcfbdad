// Playing the live run: one filter step per animation frame at speed 1 (more at higher speeds,
// as many as fit in a time budget at "max"), asked of the run's Worker; the replies go into the
// run at once and are drawn at the next animation frame. Also the frames-per-second display.

import { setText } from './dom.js';
import { Cancelled } from '../worker-client.js';

/** The longest the Worker may spend stepping for one animation frame at speeds above 1 (ms):
 * beyond it the rest is dropped, never carried over, so that the page does not fall behind. */
const STEP_BUDGET_MS = 24;
/** At speed "max", the Worker steps for this long per request, and the next request goes as soon
 * as the reply is in. */
const MAX_SPEED_BUDGET_MS = 40;

export class Playback {
  /**
   * `run()`: the current LiveRun (or null); `shown()`: whether the live run is on screen (it is
   * neither stepped nor drawn otherwise); `draw(now)`: draws what the last reply brought;
   * `onStatus()`: the play state or the run changed; `onFailure(live, message)`: a step request
   * failed; `fps`: the element of the frames-per-second display.
   */
  constructor({ run, shown, draw, onStatus, onFailure, fps, budget }) {
    this.run = run;
    this.shown = shown;
    this.draw = draw;
    this.onStatus = onStatus;
    this.onFailure = onFailure;
    this.fpsElement = fps;
    this.playing = true;
    this.endedPlaying = false; // the run came to its end (or stopped) while playing, not paused
    this.speed = 1;
    this.carry = 0; // fractional steps owed at speeds below 1
    this.dirty = false; // a step reply came in: draw at the next animation frame
    this.stepLog = []; // {t, n, filterMs}: when step replies came in, how many frames they had, the filter's ms a frame
    this.drawLog = []; // {t, ms}: when the page drew, and how long it took
    this.budgetElement = budget;
    this.tick = this.tick.bind(this);
  }

  /** Starts the animation loop. */
  start() {
    requestAnimationFrame(this.tick);
  }

  /** Forgets the owed steps and the fps measurements (a new run, the tab shown again). */
  resetClock() {
    this.carry = 0;
    this.stepLog = [];
  }

  /** `v`: a number of steps per animation frame, or Infinity ("max"). */
  setSpeed(v) {
    this.speed = v;
    this.carry = 0;
  }

  play() {
    this.playing = true;
    this.endedPlaying = false;
  }

  pause() {
    this.playing = false;
    this.endedPlaying = false;
  }

  /** Each animation frame: draw what the last step reply brought, then ask for the next steps. */
  tick(now) {
    requestAnimationFrame(this.tick);
    if (!this.shown()) return;
    const live = this.run();
    if (this.dirty && live?.ready) {
      this.dirty = false;
      this.draw(now);
    }
    // A run whose frames the page pushes (the Camera source) is not stepped on request.
    if (this.playing && live?.ready && !live.done && !live.inFlight && !live.pushed) {
      const count = this.stepsOwed();
      if (count > 0) this.requestSteps(live, count);
    }
    this.updateFps(now);
  }

  /** Steps owed this animation frame: `speed` of them, with at most one frame's work carried
   * (speeds < 1); at "max" as many as the Worker's budget allows. */
  stepsOwed() {
    if (this.speed === Infinity) return Number.MAX_SAFE_INTEGER;
    this.carry = Math.min(this.carry + this.speed, Math.max(this.speed, 1));
    const n = Math.floor(this.carry);
    this.carry -= n;
    return n;
  }

  /** Asks the Worker for `count` steps of `live`; the reply goes into the run at once (so that
   * the status is the Worker's), and is drawn at the next animation frame. */
  requestSteps(live, count) {
    live.inFlight = true;
    const budgetMs = this.speed === Infinity ? MAX_SPEED_BUDGET_MS : STEP_BUDGET_MS;
    // Paused (the Step button): the health of every frame stepped, not only now and then.
    live.client.request('step', { runId: live.id, count, budgetMs, health: !this.playing }).then((reply) => {
      live.inFlight = false;
      if (live !== this.run() || reply.stale) return;
      live.apply(reply);
      this.stepLog.push({ t: performance.now(), n: reply.rows.length, filterMs: reply.filterMs });
      this.dirty = true;
      if (live.done && this.playing) {
        this.playing = false;
        this.endedPlaying = true; // a change or Reset plays again (see main.js)
      }
      if (!this.playing || live.done) this.onStatus(); // "paused" once nothing is in flight
      else if (this.speed === Infinity && this.shown()) this.requestSteps(live, Number.MAX_SAFE_INTEGER);
    }, (e) => {
      live.inFlight = false;
      if (live !== this.run() || e instanceof Cancelled) return;
      this.onFailure(live, e.message);
    });
  }

  /** A reply to a frame the page pushed (the Camera source): into the run, drawn at the next
   * animation frame, counted in the fps. */
  pushedReply(live, reply) {
    if (live !== this.run() || reply.stale) return;
    live.apply(reply);
    this.stepLog.push({ t: performance.now(), n: reply.rows.length, filterMs: reply.filterMs });
    this.dirty = true;
    if (live.done) {
      if (this.playing) this.endedPlaying = true;
      this.playing = false;
    }
    this.onStatus();
  }

  /** The Step button: pauses, and steps one frame. */
  stepOnce() {
    this.pause();
    const live = this.run();
    if (live?.ready && !live.done && !live.inFlight) this.requestSteps(live, 1);
    this.onStatus();
  }

  /** The page drew the run in `ms` (the frame budget's drawing part). */
  drawn(ms) {
    this.drawLog.push({ t: performance.now(), ms });
  }

  /** The frame budget over the last second: the filter's ms per frame (in its Worker; the
   * tracker's too for the Camera source) and the page's drawing ms per draw, beside the 16.7 ms
   * of a 60 Hz screen. */
  updateBudget(now) {
    const el = this.budgetElement;
    if (!el) return;
    while (this.drawLog.length && this.drawLog[0].t < now - 1000) this.drawLog.shift();
    const filter = this.stepLog.filter((e) => e.filterMs !== undefined);
    const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
    if (!filter.length && !this.drawLog.length) return; // keep the last figures
    // A part with nothing in the last second (the run ended, paused) keeps its last figure.
    if (filter.length) this.lastFilterMs = mean(filter.map((e) => e.filterMs));
    if (this.drawLog.length) this.lastDrawMs = mean(this.drawLog.map((e) => e.ms));
    const f = this.lastFilterMs ?? null;
    const d = this.lastDrawMs ?? null;
    setText(el, `filter ${f === null ? '—' : f.toFixed(1)} ms · drawing ${d === null ? '—' : d.toFixed(1)} ms a frame`);
    if (f !== null) el.dataset.filterMs = f.toFixed(3);
    if (d !== null) el.dataset.drawMs = d.toFixed(3);
  }

  /** Frames processed per second over the last second of step replies. */
  updateFps(now) {
    const log = this.stepLog;
    while (log.length && log[0].t < now - 1000) log.shift();
    this.updateBudget(now);
    const el = this.fpsElement;
    if (!this.playing || log.length < 2) {
      // Keep the last measurement (data-fps) and say that it is not running now.
      const last = el.dataset.fps ? ` (last ${Number(el.dataset.fps).toFixed(1)})` : '';
      const live = this.run();
      const state = live?.error || live?.failure ? 'stopped' : live?.done ? 'done' : 'paused';
      setText(el, `${state}${last}`);
      return;
    }
    let frames = 0;
    for (let i = 1; i < log.length; i++) frames += log[i].n;
    const fps = frames / ((log[log.length - 1].t - log[0].t) / 1000);
    setText(el, `${fps.toFixed(1)} frames/s`);
    el.dataset.fps = fps.toFixed(2);
  }
}
