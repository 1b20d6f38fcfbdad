// The reconstruction in 3-D (plain WebGL, no library): the true and estimated paths, the true
// points, the map points coloured and sized by their uncertainty σ, the deleted features and the
// camera frusta, on a grid in the ground plane. Drag to orbit, shift-drag (or the right or middle
// button) to pan, the wheel to zoom, a double click to fit again. It draws what it is given (the
// Runner's estimate, the truth): no metric, nothing judged.

import { rotate } from '../model/geometry.js';
import { RUN_COLOURS } from '../model/compare.js';

const COLOURS = {
  grid: [0.86, 0.88, 0.9, 1],
  axis: [0.7, 0.73, 0.77, 1],
  truthPath: [0.84, 0.15, 0.16, 1],
  truthFuture: [0.84, 0.15, 0.16, 0.25],
  estimatePath: [0.12, 0.37, 0.84, 1],
  comparePath: [...RUN_COLOURS[1].match(/[0-9a-f]{2}/gi).map((h) => parseInt(h, 16) / 255), 1],
  truthPoint: [0.72, 0.75, 0.78, 1],
  retired: [0.12, 0.37, 0.84, 0.3],
  ray: [0.1, 0.6, 0.31, 1],
  followed: [0.11, 0.14, 0.16, 0.8],
};
/** σ (m, the RMS of the position's standard deviations) at which a map point's colour is fully
 * "uncertain" (orange); below it, blue to orange linearly in log σ from SIGMA_LOW. */
const SIGMA_LOW = 0.005;
const SIGMA_HIGH = 0.5;
/** A canvas smaller than this (CSS px) is not drawn on. */
const MIN_SIZE = 40;

const LINE_VS = `attribute vec3 p; attribute vec4 c; uniform mat4 m; varying vec4 vc;
void main() { gl_Position = m * vec4(p, 1.0); vc = c; }`;
const LINE_FS = `precision mediump float; varying vec4 vc; void main() { gl_FragColor = vc; }`;
const POINT_VS = `attribute vec3 p; attribute vec4 c; attribute float s; uniform mat4 m; uniform float dpr; varying vec4 vc;
void main() { gl_Position = m * vec4(p, 1.0); gl_PointSize = s * dpr; vc = c; }`;
const POINT_FS = `precision mediump float; varying vec4 vc;
void main() { vec2 d = gl_PointCoord - vec2(0.5); if (dot(d, d) > 0.25) discard; gl_FragColor = vc; }`;

export class View3D {
  /** `canvas`: the WebGL canvas. */
  constructor(canvas) {
    this.canvas = canvas;
    // Opaque, and multisampled only with a GPU: drawn in software (SwiftShader, llvmpipe), 4×
    // multisampling doubled the time of a draw at 964 × 392 (headless Chromium).
    this.gl = canvas.getContext('webgl', { alpha: false, antialias: !softwareWebgl(), preserveDrawingBuffer: true });
    this.up = [0, 0, 1];
    this.data = null;
    this.orbit = null; // {target, distance, azimuth, elevation}; null: fit at the next draw
    // Not drawn while scrolled out of sight (WebGL without a GPU is drawn in software); drawn
    // with the last data when it comes into sight.
    this.visible = true;
    this.stale = false;
    if (typeof IntersectionObserver !== 'undefined') {
      new IntersectionObserver((entries) => {
        this.visible = entries[entries.length - 1].isIntersecting;
        if (this.visible && this.stale) this.render();
      }).observe(canvas);
    }
    if (!this.gl) {
      canvas.dataset.webgl = 'none';
      return;
    }
    canvas.dataset.webgl = 'yes';
    canvas.dataset.antialias = String(this.gl.getContextAttributes().antialias);
    const gl = this.gl;
    this.lines = program(gl, LINE_VS, LINE_FS);
    this.points = program(gl, POINT_VS, POINT_FS);
    this.buffers = { p: gl.createBuffer(), c: gl.createBuffer(), s: gl.createBuffer() };
    this.wire();
  }

  /** The world's up axis ([x, y, z], a unit axis); the view fits again. */
  setUp(up) {
    this.up = up;
    this.orbit = null;
  }

  /** Fit again at the next draw (a new run). */
  reset() {
    this.orbit = null;
  }

  /** Draws `data` (MapView's: truthPath, truthIndex, estimatePath, truthPoints, map, retired,
   * camera, estimatePose, truthPose, compare: the second run's {path, pose} or null). */
  draw(data) {
    this.data = data;
    this.render();
  }

  /** The mouse: orbit, pan, zoom, fit. */
  wire() {
    const c = this.canvas;
    let drag = null;
    c.addEventListener('contextmenu', (e) => e.preventDefault());
    c.addEventListener('pointerdown', (e) => {
      if (!this.orbit) return;
      drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button !== 0 };
      c.setPointerCapture?.(e.pointerId);
    });
    c.addEventListener('pointermove', (e) => {
      if (!drag || !this.orbit) return;
      const dx = e.clientX - drag.x;
      const dy = e.clientY - drag.y;
      drag.x = e.clientX;
      drag.y = e.clientY;
      const o = this.orbit;
      if (drag.pan) {
        const { right, upScreen } = this.basis();
        const k = (o.distance * 1.2) / Math.max(c.clientHeight, 1);
        for (let i = 0; i < 3; i++) o.target[i] += k * (-dx * right[i] + dy * upScreen[i]);
      } else {
        o.azimuth -= dx * 0.01;
        o.elevation = Math.max(-1.55, Math.min(1.55, o.elevation + dy * 0.01));
      }
      this.render();
    });
    const end = () => {
      drag = null;
    };
    c.addEventListener('pointerup', end);
    c.addEventListener('pointercancel', end);
    c.addEventListener('wheel', (e) => {
      if (!this.orbit) return;
      e.preventDefault();
      this.orbit.distance *= Math.exp(Math.sign(e.deltaY) * 0.12);
      this.render();
    }, { passive: false });
    c.addEventListener('dblclick', () => {
      this.orbit = null;
      this.render();
    });
  }

  /** Two axes perpendicular to `up`, making a right-handed frame with it. */
  groundAxes() {
    const u = this.up;
    const a = Math.abs(u[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    const e1 = normalize(sub(a, scale(u, dot(a, u))));
    return [e1, cross(u, e1)];
  }

  /** The eye's position and its screen axes in the world. */
  basis() {
    const o = this.orbit;
    const [e1, e2] = this.groundAxes();
    const ce = Math.cos(o.elevation);
    const dir = add(add(scale(e1, ce * Math.cos(o.azimuth)), scale(e2, ce * Math.sin(o.azimuth))), scale(this.up, Math.sin(o.elevation)));
    const eye = add(o.target, scale(dir, o.distance));
    const forward = scale(dir, -1);
    const right = normalize(cross(forward, this.up));
    const upScreen = cross(right, forward);
    return { eye, forward, right, upScreen };
  }

  /** Target and distance that show the paths and the map. */
  fit(data) {
    const pts = [...(data.truthPath ?? []), ...(data.estimatePath ?? []), ...(data.compare?.path ?? []), ...(data.map ?? []).map((p) => p.position).filter(Boolean)];
    if (!pts.length) return null;
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (const p of pts) for (let i = 0; i < 3; i++) {
      if (!Number.isFinite(p[i])) continue;
      lo[i] = Math.min(lo[i], p[i]);
      hi[i] = Math.max(hi[i], p[i]);
    }
    if (!lo.every(Number.isFinite)) return null;
    const target = lo.map((v, i) => (v + hi[i]) / 2);
    const size = Math.max(Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]), 0.1);
    const floor = Math.min(...pts.filter((p) => p.every(Number.isFinite)).map((p) => dot(p, this.up)));
    return { target, distance: 1.3 * size, azimuth: -1.1, elevation: 0.55, size, floor };
  }

  /** Draws now if a draw was skipped while out of sight (for the PNG). */
  flush() {
    if (this.stale) this.render({ offScreen: true });
  }

  render({ offScreen = false } = {}) {
    const gl = this.gl;
    const data = this.data;
    if (!gl || !data) return;
    if (!this.visible && !offScreen) {
      this.stale = true;
      return;
    }
    this.stale = false;
    const dpr = window.devicePixelRatio || 1;
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    if (w < MIN_SIZE || h < MIN_SIZE) return; // no room (a hidden or squeezed canvas)
    if (this.canvas.width !== Math.round(w * dpr) || this.canvas.height !== Math.round(h * dpr)) {
      this.canvas.width = Math.round(w * dpr);
      this.canvas.height = Math.round(h * dpr);
    }
    if (!this.orbit) this.orbit = this.fit(data);
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    gl.clearColor(1, 1, 1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!this.orbit) return;
    const o = this.orbit;
    const { eye, forward, right, upScreen } = this.basis();
    const near = o.distance / 100;
    const far = o.distance * 10 + o.size * 4;
    const mvp = multiply(perspective(0.9, w / h, near, far), lookAt(eye, forward, right, upScreen));
    this.canvas.dataset.orbit = [o.azimuth, o.elevation, o.distance, ...o.target].map((v) => v.toFixed(3)).join(',');

    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    gl.enable(gl.DEPTH_TEST);

    // Lines: the grid, the paths, the frusta.
    const lp = [];
    const lc = [];
    const seg = (a, b, colour) => {
      lp.push(...a, ...b);
      lc.push(...colour, ...colour);
    };
    const path = (points, colour) => {
      for (let i = 1; i < points.length; i++) seg(points[i - 1], points[i], colour);
    };
    this.grid(o, seg);
    if (data.truthPath) {
      path(data.truthPath, COLOURS.truthFuture);
      path(data.truthPath.slice(0, data.truthIndex + 1), COLOURS.truthPath);
    }
    path(data.estimatePath ?? [], COLOURS.estimatePath);
    if (data.compare) path(data.compare.path ?? [], COLOURS.comparePath);
    const depth = 0.05 * o.size;
    if (data.compare?.pose) frustum(data.compare.pose, data.camera, depth, COLOURS.comparePath, seg);
    if (data.truthPose) frustum(data.truthPose, data.camera, depth, COLOURS.truthPath, seg);
    if (data.estimatePose) frustum(data.estimatePose, data.camera, depth, COLOURS.estimatePath, seg);
    // A step's new features: their rays over their 95 % depth interval.
    for (const r of data.rays ?? []) seg(r.from, r.to, COLOURS.ray);
    // The feature followed: a line from the camera to it.
    const followed = data.highlight == null ? null : (data.map ?? []).find((p) => p.id === data.highlight);
    if (followed?.position && data.estimatePose) seg(data.estimatePose.position, followed.position, COLOURS.followed);
    this.canvas.dataset.rays = String(data.rays?.length ?? 0);
    this.drawArrays(this.lines, gl.LINES, lp, lc, null, mvp, dpr);

    // Points: the true points, the deleted features, the map by σ.
    const pp = [];
    const pc = [];
    const ps = [];
    for (const [, x, y, z] of data.truthPoints ?? []) {
      pp.push(x, y, z);
      pc.push(...COLOURS.truthPoint);
      ps.push(3);
    }
    let retired = 0;
    for (const p of data.retired ?? []) {
      if (!p.position) continue;
      pp.push(...p.position);
      pc.push(...COLOURS.retired);
      ps.push(3);
      retired += 1;
    }
    let shown = 0;
    for (const p of data.map ?? []) {
      if (!p.position || !p.position.every(Number.isFinite)) continue;
      const sigma = p.covariance ? Math.sqrt(Math.max(0, (p.covariance[0][0] + p.covariance[1][1] + p.covariance[2][2]) / 3)) : SIGMA_HIGH;
      const t = Math.max(0, Math.min(1, Math.log(sigma / SIGMA_LOW) / Math.log(SIGMA_HIGH / SIGMA_LOW)));
      pp.push(...p.position);
      pc.push(...sigmaColour(t));
      ps.push(4 + 8 * t);
      shown += 1;
    }
    this.drawArrays(this.points, gl.POINTS, pp, pc, ps, mvp, dpr);
    this.canvas.dataset.points = String(shown);
    // The paths drawn (for the tests): their vertex counts, the estimate's then the second run's.
    this.canvas.dataset.paths = [data.estimatePath?.length ?? 0, ...(data.compare ? [data.compare.path?.length ?? 0] : [])].join(',');
    this.canvas.dataset.retired = String(retired);
    this.canvas.dataset.draws = String(Number(this.canvas.dataset.draws ?? 0) + 1); // for the tests
  }

  /** Grid lines in the ground plane through the target (its height the target's), 10 cells. */
  grid(o, seg) {
    const [e1, e2] = this.groundAxes();
    const step = niceStep(o.size / 8);
    const n = 8;
    const base = sub(o.target, scale(this.up, dot(o.target, this.up)));
    const h = scale(this.up, o.floor);
    const c1 = Math.round(dot(base, e1) / step) * step;
    const c2 = Math.round(dot(base, e2) / step) * step;
    const at = (a, b) => add(add(scale(e1, a), scale(e2, b)), h);
    for (let i = -n; i <= n; i++) {
      const colour = i === 0 ? COLOURS.axis : COLOURS.grid;
      seg(at(c1 + i * step, c2 - n * step), at(c1 + i * step, c2 + n * step), colour);
      seg(at(c1 - n * step, c2 + i * step), at(c1 + n * step, c2 + i * step), colour);
    }
  }

  drawArrays(prog, mode, positions, colours, sizes, mvp, dpr) {
    const gl = this.gl;
    if (!positions.length) return;
    gl.useProgram(prog.program);
    gl.uniformMatrix4fv(prog.uniforms.m, false, new Float32Array(mvp));
    if (prog.uniforms.dpr) gl.uniform1f(prog.uniforms.dpr, dpr);
    const bind = (buffer, name, values, size) => {
      const loc = prog.attributes[name];
      if (loc < 0) return;
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(values), gl.DYNAMIC_DRAW);
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, size, gl.FLOAT, false, 0, 0);
    };
    bind(this.buffers.p, 'p', positions, 3);
    bind(this.buffers.c, 'c', colours, 4);
    if (sizes) bind(this.buffers.s, 's', sizes, 1);
    gl.drawArrays(mode, 0, positions.length / 3);
  }
}

/** Whether this browser draws WebGL in software (its renderer, unmasked where it may be, names a
 * software rasteriser). */
function softwareWebgl() {
  const gl = document.createElement('canvas').getContext('webgl');
  if (!gl) return false;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const renderer = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|softpipe|software/i.test(renderer);
}

/** Blue (certain) through violet to orange (uncertain) for t in [0, 1]. */
function sigmaColour(t) {
  const stops = [[0.12, 0.37, 0.84], [0.6, 0.3, 0.75], [0.88, 0.48, 0]];
  const k = Math.min(1, Math.floor(t * 2));
  const f = t * 2 - k;
  const [a, b] = [stops[k], stops[k + 1]];
  return [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f, 0.9];
}

/** The camera's frustum: its centre joined to the image corners back-projected to `depth`. */
function frustum(pose, camera, depth, colour, seg) {
  const corners = [[0, 0], [camera.width, 0], [camera.width, camera.height], [0, camera.height]].map(([u, v]) => {
    const r = rotate(pose.rotation, [((u - camera.cx) / camera.fx) * depth, ((v - camera.cy) / camera.fy) * depth, depth]);
    return add(pose.position, r);
  });
  for (let i = 0; i < 4; i++) {
    seg(pose.position, corners[i], colour);
    seg(corners[i], corners[(i + 1) % 4], colour);
  }
}

function niceStep(x) {
  const k = 10 ** Math.floor(Math.log10(x));
  const m = x / k;
  return (m < 2 ? 1 : m < 5 ? 2 : 5) * k;
}

function program(gl, vs, fs) {
  const shader = (type, source) => {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(`3-D view shader: ${gl.getShaderInfoLog(s)}`);
    return s;
  };
  const p = gl.createProgram();
  gl.attachShader(p, shader(gl.VERTEX_SHADER, vs));
  gl.attachShader(p, shader(gl.FRAGMENT_SHADER, fs));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`3-D view program: ${gl.getProgramInfoLog(p)}`);
  return {
    program: p,
    attributes: { p: gl.getAttribLocation(p, 'p'), c: gl.getAttribLocation(p, 'c'), s: gl.getAttribLocation(p, 's') },
    uniforms: { m: gl.getUniformLocation(p, 'm'), dpr: gl.getUniformLocation(p, 'dpr') },
  };
}

// Column-major 4×4 matrices, as WebGL takes them.

function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2);
  return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / (near - far), -1, 0, 0, (2 * far * near) / (near - far), 0];
}

function lookAt(eye, forward, right, up) {
  return [
    right[0], up[0], -forward[0], 0,
    right[1], up[1], -forward[1], 0,
    right[2], up[2], -forward[2], 0,
    -dot(right, eye), -dot(up, eye), dot(forward, eye), 1,
  ];
}

function multiply(a, b) {
  const out = new Array(16).fill(0);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) for (let k = 0; k < 4; k++) out[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return out;
}

const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const scale = (a, k) => [a[0] * k, a[1] * k, a[2] * k];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const normalize = (a) => scale(a, 1 / (Math.hypot(...a) || 1));
