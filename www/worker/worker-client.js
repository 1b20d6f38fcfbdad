// The page's side of a Worker (worker.js, whose header lists the requests): requests as
// promises, progress callbacks, and termination. No DOM.

/** The error of a request whose Worker was terminated (Cancel, or replaced). */
export class Cancelled extends Error {
  constructor(reason) {
    super(reason);
    this.name = 'Cancelled';
  }
}

export class WorkerClient {
  constructor() {
    this.worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    this.pending = new Map(); // id → {resolve, reject, onProgress}
    this.nextId = 1;
    this.memory = 0; // bytes of the Worker's wasm memory, as last reported
    this.dead = null; // why the Worker is gone, once it is
    this.worker.onmessage = (event) => this.receive(event.data);
    this.worker.onerror = (event) => {
      event.preventDefault();
      this.fail(new Error(`the worker stopped: ${event.message || 'it could not be started'}`));
    };
    this.worker.onmessageerror = () => this.fail(new Error('the worker sent a message that could not be read'));
  }

  /** Sends a request; resolves to the reply's fields, rejects with the Worker's message.
   * `transfer`: buffers of the payload moved to the Worker, not copied (a camera frame). */
  request(type, payload = {}, { onProgress, transfer = [] } = {}) {
    if (this.dead) return Promise.reject(this.dead);
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress });
      this.worker.postMessage({ id, type, ...payload }, transfer);
    });
  }

  receive(message) {
    if (message.memory !== undefined) this.memory = message.memory;
    const p = this.pending.get(message.id);
    if (!p) return;
    if (message.progress) {
      this.memory = message.progress.memory;
      p.onProgress?.(message.progress);
      return;
    }
    this.pending.delete(message.id);
    if (message.ok) {
      p.resolve(message);
      return;
    }
    const error = new Error(message.message);
    if (message.fatal) {
      // The wasm trapped: the instance cannot be trusted any more.
      this.fail(error);
      this.worker.terminate();
    }
    p.reject(error);
  }

  /** Whether a request is waiting for its reply. */
  get busy() {
    return this.pending.size > 0;
  }

  /** Stops the Worker (its memory is freed); pending requests reject with `Cancelled`. */
  terminate(reason = 'cancelled') {
    if (this.dead) return;
    this.worker.terminate();
    this.fail(new Cancelled(reason));
  }

  fail(error) {
    this.dead ??= error;
    for (const p of this.pending.values()) p.reject(error);
    this.pending.clear();
  }
}
