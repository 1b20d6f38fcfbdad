// Small DOM helpers of the page's modules, and its three message boxes (the run's error, the
// panel's error, the notice). Text is only ever set as text.

export const $ = (id) => document.getElementById(id);

/** Sets a text only when it changes, so that an idle page does not lay out every frame. */
export function setText(el, text) {
  if (el.textContent !== text) el.textContent = text;
}

/** While a run plays, the texts that would change every frame (the status line, the fps, the
 * frame budget, the timeline's label) change at most this often (ms); their data attributes, what
 * the tests and the benches read, every frame. A changed text lays the page out and paints it
 * again: about 3 ms of each 16.7-ms frame on the page's thread at 1366 × 768 without a GPU (a
 * Chromium trace), for digits nobody reads at 60 a second. */
export const LIVE_TEXT_MS = 100;
const liveTextAt = new WeakMap(); // element → when its text was last set

/** setText; while `playing`, at most once every LIVE_TEXT_MS for `el` (a text skipped is set by
 * a later call: the callers set theirs again every frame, and at once when not playing). True
 * if `el` shows `text` now (a caller's data attributes that must agree with it go with it). */
export function setLiveText(el, text, playing) {
  if (el.textContent === text) return true;
  const now = performance.now();
  if (playing && now - (liveTextAt.get(el) ?? -Infinity) < LIVE_TEXT_MS) return false;
  el.textContent = text;
  liveTextAt.set(el, now);
  return true;
}

export function hide(el) {
  el.hidden = true;
}

export function clearCanvas(canvas) {
  canvas.getContext('2d').clearRect(0, 0, canvas.width, canvas.height);
}

/** The filter's (or the run's start's) error, above the views. */
export function showRunError(message) {
  const el = $('run-error');
  setText(el, message);
  el.hidden = false;
}

/** A parameter's error, at the panel. */
export function showParamError(message) {
  const el = $('param-error');
  el.textContent = message;
  el.hidden = false;
}

/** A note about the page's state (a link's parameters waiting for an upload, a Cancel). */
export function showNotice(message) {
  const el = $('notice');
  el.textContent = message;
  el.hidden = false;
}

/** Hides the run's and the panel's errors (a new run). */
export function hideErrors() {
  hide($('run-error'));
  hide($('param-error'));
}

/** Enables the option `value` of the source menu, with its new label. */
export function enableSource(value, label) {
  const option = $('source').querySelector(`option[value="${value}"]`);
  option.disabled = false;
  option.textContent = label;
}

/** Disables the option `value` of the source menu (its data are gone). */
export function disableSource(value, label) {
  const option = $('source').querySelector(`option[value="${value}"]`);
  option.disabled = true;
  option.textContent = label;
}
