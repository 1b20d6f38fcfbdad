// The two tabs: the live run (the views, the plots, the sidebar's parameters) and the Experiments
// panel. Arrow keys move between them.

import { $ } from '../views/dom.js';

const TABS = ['live', 'experiments'];

export class Tabs {
  /** `onChange(tab)`: after another tab was shown. */
  constructor(onChange) {
    this.onChange = onChange;
    this.current = 'live';
  }

  /** Shows the live run or the Experiments panel. */
  set(tab) {
    if (tab === this.current) return;
    this.current = tab;
    $('page').dataset.tab = tab;
    for (const t of TABS) {
      const button = $(`tab-${t}`);
      button.setAttribute('aria-selected', String(t === tab));
      button.tabIndex = t === tab ? 0 : -1;
      $(t).hidden = t !== tab;
    }
    this.onChange(tab);
  }

  wire() {
    for (const t of TABS) {
      const button = $(`tab-${t}`);
      button.addEventListener('click', () => this.set(t));
      button.addEventListener('keydown', (ev) => {
        if (ev.key !== 'ArrowRight' && ev.key !== 'ArrowLeft') return;
        const next = TABS[(TABS.indexOf(t) + (ev.key === 'ArrowRight' ? 1 : TABS.length - 1)) % TABS.length];
        this.set(next);
        $(`tab-${next}`).focus();
      });
    }
  }
}
