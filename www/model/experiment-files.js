// The files of the Experiments panel's experiments: a shipped experiment (examples/experiments/)
// and the files it refers to, fetched from the page's server once each; an uploaded one's, given
// by name with it. No DOM.

import { fetchText } from './bundles.js';
import { plural } from './experiment.js';

/** Where the shipped experiments are, beside the page. */
const SHIPPED_DIR = new URL('../../examples/experiments/', import.meta.url);

export class ExperimentFiles {
  /** `wasm`: the page's module (its `experimentFiles(json)`: the paths an experiment refers to). */
  constructor(wasm) {
    this.wasm = wasm;
    this.shippedTexts = new Map(); // file → text, once fetched
    this.referenced = new Map(); // URL → text of a file a shipped experiment refers to, once fetched
    this.uploads = new Map(); // file name → text: the uploaded files an experiment refers to
  }

  /** Whether the shipped experiment `file` is fetched already. */
  isFetched(file) {
    return this.shippedTexts.has(file);
  }

  /** The text of the shipped experiment `file`, fetched once. */
  async shipped(file) {
    if (!this.shippedTexts.has(file)) {
      const url = new URL(encodeURIComponent(file), SHIPPED_DIR);
      this.shippedTexts.set(file, await fetchText(url.href, file));
    }
    return this.shippedTexts.get(file);
  }

  /**
   * `{path: text}` of the files `text` refers to (`{"file": path}`, wasm `experimentFiles`): for
   * a shipped experiment (`shipped`) fetched beside it from this page's server, for an upload
   * taken from the files uploaded with it (matched by file name). Throws, naming what is
   * missing; an experiment that is not JSON gives `{}` (the check then says what is wrong with
   * it).
   */
  async filesFor(text, name, shipped) {
    let refs;
    try {
      refs = this.wasm.experimentFiles(text);
    } catch {
      return {};
    }
    const files = {};
    if (shipped) {
      const base = new URL(encodeURIComponent(name), SHIPPED_DIR);
      for (const ref of refs) {
        const url = new URL(ref, base).href;
        if (!this.referenced.has(url)) this.referenced.set(url, await fetchText(url, `${name} refers to ${ref}, which`));
        files[ref] = this.referenced.get(url);
      }
      return files;
    }
    const missing = [];
    for (const ref of refs) {
      const given = this.uploads.get(ref.split(/[\\/]/).pop());
      if (given === undefined) missing.push(ref);
      else files[ref] = given;
    }
    if (missing.length) {
      throw new Error(`${name} refers to ${plural(missing.length, 'file')} not given yet: ${missing.join(', ')} — add ${missing.length > 1 ? 'them' : 'it'} under "files it refers to" (matched by file name)`);
    }
    return files;
  }
}
