// Playing the live run: one filter step per animation frame at speed 1 (more at higher speeds,
// as many as fit in a time budget at "max"), asked of the run's Worker ahead of the animation
// frames that draw them; and the frames-per-second display.
//
// Pipelined: a step reply waits in the run (LiveRun `waiting`) for the animation frame that draws
// it, and the next step is asked for as soon as a reply is in (up to AHEAD replies asked for and
// not drawn), so that the Worker steps frame k + 1 while the page waits for the animation frame
// that draws frame k: a round trip (messages, the step, the Runner's bookkeeping) longer than the
// time left in one animation frame costs no frame, as long as the Worker steps faster than the
// screen draws. A reply is applied to the run only when it is drawn (at the same animation frame,
// just before), so the status line, the summary, the timeline's range and the downloads' frame
// count are of frames drawn, never of frames the Worker has stepped ahead. Paused (Pause, the
// Step button, the timeline), nothing more is asked for and what was already asked for is drawn
// at the next animation frame, so that the paused page shows every frame the Worker has stepped
// (its map and report downloads agree with what is shown); the status says "pausing" until then.

import { setLiveText, setText } from '../views/dom.js';
import { Cancelled } from '../worker/worker-client.js';

/** The longest the Worker may spend stepping for one animation frame at speeds above 1 (ms):
 * beyond it the rest is dropped, never carried over, so that the page does not fall behind. */
const STEP_BUDGET_MS = 24;
/** At speed "max", the Worker steps for this long per request, and the next request goes as soon
 * as the reply is in. */
const MAX_SPEED_BUDGET_MS = 40;
/** At speeds up to 64×, at most this many step replies asked for and not drawn yet (in flight or
 * waiting): one drawn at the next animation frame while the Worker steps the one after. */
const AHEAD = 2;

export class Playback {
  /**
   * `run()`: the current LiveRun (or null); `shown()`: whether the live run is on screen (it is
   * neither stepped nor drawn otherwise); `draw(now)`: draws the replies just applied
   * (and the status line);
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
    this.carry = 0; // the fraction of a frame owed at speeds below 1
    this.stepLog = []; // {t, n, filterMs}: when step replies were drawn, how many frames they had, the filter's ms a frame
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
    this.release(this.run());
    this.playing = true;
    this.endedPlaying = false;
  }

  /** A traced step held for its stages (app/stages.js) goes into the run's replies to draw, so
   * that what comes next is the frame after it. */
  release(live) {
    if (!live?.held) return;
    live.waiting.push({ reply: live.held });
    live.held = null;
    this.onRelease?.();
  }

  pause() {
    this.playing = false;
    this.endedPlaying = false;
  }

  /** Each animation frame: apply and draw the step replies due, then ask for the next steps. */
  tick(now) {
    requestAnimationFrame(this.tick);
    if (!this.shown()) return;
    const live = this.run();
    if (live?.ready) {
      const due = this.repliesDue(live);
      for (const { reply, onApply } of due) this.apply(live, reply, onApply);
      if (due.length) this.draw(now); // the status line too (main.js render): what was just drawn
      this.askAhead(live);
    }
    this.updateFps(now);
  }

  /** The replies of `live` to apply and draw at this animation frame (taken out of its
   * `waiting`): one at speeds 1× to 64× (each has that many steps), one every 1/speed frames
   * below 1× (a frame owed while none is in is drawn when one comes, at most one owed), every one
   * at "max" (each is a time budget's steps), paused (what was asked for before the pause, or the
   * Step button's one frame) and for the Camera source (its frames come at the camera's pace). */
  repliesDue(live) {
    const w = live.waiting;
    if (!w.length) {
      if (this.speed < 1) this.carry = Math.min(this.carry + this.speed, 1);
      return [];
    }
    if (!this.playing || this.speed === Infinity || live.pushed) return w.splice(0);
    if (this.speed < 1) {
      this.carry = Math.min(this.carry + this.speed, 1);
      if (this.carry < 1) return [];
      this.carry -= 1;
    }
    return w.splice(0, 1);
  }

  /** A reply into the run (just before it is drawn), counted in the fps; at the run's end the
   * playing stops. */
  apply(live, reply, onApply) {
    onApply?.();
    live.apply(reply);
    this.stepLog.push({ t: performance.now(), n: reply.rows.length, filterMs: reply.filterMs });
    if (live.done && this.playing) {
      this.playing = false;
      this.endedPlaying = true; // a change or Reset plays again (see main.js)
    }
  }

  /** Asks for the next steps of `live` if they are due: playing, on screen, nothing in flight,
   * fewer than AHEAD replies not drawn (at "max": as soon as the last one is in), and the Worker
   * not at the run's end. The Camera source's frames are pushed by the page, not asked for. */
  askAhead(live) {
    if (!this.playing || !this.shown() || live.pushed || live.inFlight || live.held || live.steppedAll) return;
    if (this.speed !== Infinity && live.waiting.length + 1 > AHEAD) return;
    this.requestSteps(live, this.speed === Infinity ? Number.MAX_SAFE_INTEGER : Math.max(1, Math.floor(this.speed)));
  }

  /** Asks the Worker for `count` steps of `live`; the reply waits in the run for the animation
   * frame that draws it, and the next steps are asked for at once (askAhead). */
  requestSteps(live, count) {
    this.request(live, { count }).then((reply) => {
      if (!reply) return;
      live.waiting.push({ reply });
      if (live.ready) this.askAhead(live);
    });
  }

  /** Asks the Worker for steps of `live` (`count`; `trace`: one frame with its stages); resolves
   * to the reply, or null (a run no longer current, a failure, which onFailure has said). */
  async request(live, { count, trace = false }) {
    live.inFlight = true;
    const budgetMs = this.speed === Infinity ? MAX_SPEED_BUDGET_MS : STEP_BUDGET_MS;
    try {
      // Paused (the Step button): the health of every frame stepped, not only now and then.
      const reply = await live.client.request('step', { runId: live.id, count, budgetMs, health: !this.playing, trace });
      live.inFlight = false;
      return live !== this.run() || reply.stale ? null : reply;
    } catch (e) {
      live.inFlight = false;
      if (live === this.run() && !(e instanceof Cancelled)) this.onFailure(live, e.message);
      return null;
    }
  }

  /** A reply to a frame the page pushed (the Camera source): it waits in the run for the next
   * animation frame, which applies and draws it (with every other one in by then), counted in the
   * fps. `onApply()`: called just before it is applied (the camera's picture of that frame). */
  pushedReply(live, reply, onApply) {
    if (live !== this.run() || reply.stale) return;
    live.waiting.push({ reply, onApply });
  }

  /** The Step button: pauses, and steps one frame — once what was asked for before is drawn:
   * pressed while playing (or while the last step is not drawn yet) it only pauses, so that the
   * step is always the frame after the one shown. */
  stepOnce() {
    this.pause();
    const live = this.run();
    if (live?.held) {
      this.release(live); // the frame of the stages shown is the step
      this.onStatus();
      return;
    }
    if (live?.ready && !live.done && !live.pending) this.requestSteps(live, 1);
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
    // Rounded once, to the data attributes' 3 decimals, so that the text is their rounding
    // (2.6504 shown from 2.650 as "2.7" would not be 2.650's "2.6").
    const f = this.lastFilterMs == null ? null : Number(this.lastFilterMs.toFixed(3));
    const d = this.lastDrawMs == null ? null : Number(this.lastDrawMs.toFixed(3));
    if (!setLiveText(el, `filter ${f === null ? '—' : f.toFixed(1)} ms · drawing ${d === null ? '—' : d.toFixed(1)} ms a frame`, this.playing)) return;
    if (f !== null) el.dataset.filterMs = f.toFixed(3);
    if (d !== null) el.dataset.drawMs = d.toFixed(3);
  }

  /** Frames drawn per second over the last second of step replies drawn. */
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
    if (setLiveText(el, `${fps.toFixed(1)} frames/s`, true)) el.dataset.fps = fps.toFixed(2);
  }
}
