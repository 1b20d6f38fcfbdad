// The page's guidance: the "what you are seeing" overlay of a first visit (once dismissed it stays
// so, remembered in localStorage; the Help button is always there), the help panel (the <dialog>
// in index.html, its text in www/help.html: a paragraph per view and plot, and the glossary; its
// list of presets is made here), and the presets above the controls, each a link (its query
// string) that a click applies in place. Text is only ever set as text (the help's markup is the
// page's own file, never a user's).

import { PRESETS } from '../model/presets.js';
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

  /** The overlay, on a first visit only. */
  firstVisit() {
    let seen = false;
    try {
      seen = storage()?.getItem(SEEN_KEY) === '1';
    } catch {
      seen = false;
    }
    if (!seen) $('guide').showModal();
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
    $('guide').addEventListener('close', () => this.remember());
    // A click on the backdrop (outside the dialog's box) closes it.
    for (const id of ['guide', 'help']) {
      $(id).addEventListener('click', (ev) => {
        if (ev.target === $(id)) $(id).close();
      });
    }
  }

  /** Marks the preset the page's state is (or none), and says what it teaches. */
  showPreset(preset) {
    for (const a of $('preset-list').querySelectorAll('a')) {
      if (a.dataset.preset === preset?.id) a.setAttribute('aria-current', 'true');
      else a.removeAttribute('aria-current');
    }
    const note = $('preset-note');
    note.dataset.preset = preset?.id ?? '';
    note.textContent = preset
      ? `${preset.title}: ${preset.teaches}`
      : 'Your own settings. Each preset above is one click (and a link) and teaches one thing; Help explains the views, the plots and the terms.';
  }
}
