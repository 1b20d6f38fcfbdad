// Small DOM helpers of the page's modules, and its three message boxes (the run's error, the
// panel's error, the notice). Text is only ever set as text.

export const $ = (id) => document.getElementById(id);

/** Sets a text only when it changes, so that an idle page does not lay out every frame. */
export function setText(el, text) {
  if (el.textContent !== text) el.textContent = text;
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
