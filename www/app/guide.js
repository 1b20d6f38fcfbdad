// The page's guidance: the "what you are seeing" overlay of a first visit (once dismissed it stays
// so, remembered in localStorage; the Help button is always there), the help panel (the <dialog>
// in index.html, its text in www/help.html: a paragraph per view and plot, one step of the filter
// and the glossary; its list of presets is made here; any link of the page with `data-help`
// opens it at that section), and the presets above the controls, each a link (its query string)
// that a click applies in place, with the note of the preset the page's state is — or is near,
// named with what differs and a link back. Text is only ever set as text (the help's markup is
// the page's own file, never a user's).

import { PRESETS, describeChange } from '../model/presets.js';
import { fetchText } from '../model/bundles.js';
import { $ } from '../views/dom.js';

/** The help's text (its dialog is in index.html). */
const HELP_URL = new URL('../help.html', import.meta.url);

/** Puts the help's text (www/help.html) into its dialog; resolves once it is there (or, if it
 * could not be fetched, the dialog says why). Never rejects: the page runs without its help. */
export async function loadHelp() {
  const body = $('help').querySelector('.help-body');
  try {
    const template = document.createElement('template');
    template.innerHTML = await fetchText(HELP_URL.href, 'www/help.html');
    body.replaceChildren(template.content);
  } catch (e) {
    const p = document.createElement('p');
    p.textContent = `The help is not here: ${e.message}.`;
    body.replaceChildren(p);
  }
}

/** The localStorage key that says the overlay was dismissed. */
export const SEEN_KEY = 'monoslam.guide-seen';

/** localStorage, or null where it is not to be had (a sandboxed frame, storage turned off). */
function storage() {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
}

export class Guide {
  /** `onPreset(preset)`: a preset (presets.js) was chosen; the page applies its query. */
  constructor({ onPreset }) {
    this.onPreset = onPreset;
  }

  /**
   * The overlay, on a first visit to the page's own address only: a link with a query (a preset's,
   * a shared run's) plays its run at once, and the overlay waits for a visit without one.
   * `onDone()` is called once when the overlay is closed (Got it, Escape, the backdrop) or, closed
   * by "Open the help", when the help is closed: the run waits behind both (the page pauses it) so
   * that the learner sees it from its first frame. Returns whether the overlay is shown.
   */
  firstVisit(search, onDone) {
    let seen = false;
    try {
      seen = storage()?.getItem(SEEN_KEY) === '1';
    } catch {
      seen = false;
    }
    if (seen || [...new URLSearchParams(search)].length > 0) return false;
    this.afterGuide = onDone;
    $('guide').showModal();
    return true;
  }

  /** The first visit's overlay and the help it opened (if it did) are closed: onDone, once. */
  guideDone() {
    const done = this.afterGuide;
    this.afterGuide = null;
    done?.();
  }

  /** Closes the overlay and remembers it (also when closed with Escape). */
  remember() {
    try {
      storage()?.setItem(SEEN_KEY, '1');
    } catch {
      // storage full or refused: the overlay will show again next time, nothing worse
    }
  }

  openHelp(section = null) {
    const help = $('help');
    if (!help.open) help.showModal();
    const target = section ? help.querySelector(`#${section}`) : null;
    if (target) target.scrollIntoView({ block: 'start' });
    else help.querySelector('.help-body').scrollTop = 0;
  }

  /** A link that a plain click applies in place (a modified click opens it as a link). */
  presetLink(preset, text) {
    const a = document.createElement('a');
    a.href = `?${preset.query}`;
    a.dataset.preset = preset.id;
    a.textContent = text;
    a.addEventListener('click', (ev) => {
      if (ev.button !== 0 || ev.ctrlKey || ev.metaKey || ev.shiftKey || ev.altKey) return;
      ev.preventDefault();
      if ($('help').open) $('help').close();
      this.onPreset(preset);
    });
    return a;
  }

  wire() {
    const list = $('preset-list');
    for (const preset of PRESETS) {
      const a = this.presetLink(preset, preset.title);
      a.className = 'preset';
      a.title = preset.teaches;
      list.append(a);
    }
    const dl = $('help-presets');
    for (const preset of dl ? PRESETS : []) {
      const dt = document.createElement('dt');
      dt.append(this.presetLink(preset, preset.title));
      const dd = document.createElement('dd');
      dd.textContent = preset.teaches;
      dl.append(dt, dd);
    }
    $('help-button').addEventListener('click', () => this.openHelp());
    $('help-close').addEventListener('click', () => $('help').close());
    $('guide-close').addEventListener('click', () => $('guide').close());
    $('guide-help').addEventListener('click', () => {
      $('guide').close();
      this.openHelp();
    });
    $('guide').addEventListener('close', () => {
      this.remember();
      // Closed by "Open the help": the help is open by now (a dialog's close event comes after).
      if (!$('help').open) this.guideDone();
    });
    $('help').addEventListener('close', () => this.guideDone());
    // A link to a section of the help (the health box's, the note's): opens it there.
    document.addEventListener('click', (ev) => {
      const a = ev.target.closest?.('a[data-help]');
      if (!a || ev.button !== 0 || ev.ctrlKey || ev.metaKey || ev.shiftKey || ev.altKey) return;
      ev.preventDefault();
      this.openHelp(a.dataset.help);
    });
    // A click on the backdrop (outside the dialog's box) closes it.
    for (const id of ['guide', 'help']) {
      $(id).addEventListener('click', (ev) => {
        if (ev.target === $(id)) $(id).close();
      });
    }
  }

  /**
   * Marks the preset the page's state is and says what it teaches; `match` is presets.js
   * `presetMatch`'s: {preset, changes} or null. A state near a preset (the preset with changes:
   * the learner followed its advice) keeps its note, says what differs, and links back to it;
   * none near: the learner's own settings.
   */
  showPreset(match) {
    const exact = match && match.changes.length === 0 ? match.preset : null;
    for (const a of $('preset-list').querySelectorAll('a')) {
      if (a.dataset.preset === exact?.id) a.setAttribute('aria-current', 'true');
      else a.removeAttribute('aria-current');
    }
    const note = $('preset-note');
    // The same note is not made again (its link back stays the element under the pointer: a
    // number box's change on blur re-runs and comes here between the press and the click).
    const key = match ? `${match.preset.id}?${match.changes.map((c) => `${c.key}=${c.value}`).join('&')}` : '';
    if (note.dataset.key === key && note.textContent) return;
    note.dataset.key = key;
    note.dataset.preset = match?.preset.id ?? '';
    note.dataset.changes = match ? String(match.changes.length) : '';
    if (!match) {
      note.textContent = 'Your own settings. Each preset above is one click (and a link) and teaches one thing; Help explains the views, the plots and the terms.';
    } else if (exact) {
      note.textContent = `${exact.title}: ${exact.teaches}`;
    } else {
      const { preset, changes } = match;
      note.replaceChildren(
        `${preset.title}, changed: ${changes.map(describeChange).join(', ')}. The preset's note (of its own run): ${preset.teaches} `,
        this.presetLink(preset, `Back to "${preset.title}"`),
      );
    }
  }
}
