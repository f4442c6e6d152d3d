// The page: starts the simulation worker with the threads or the single-threaded module, builds the controls
// from the core's parameter declarations, draws every frame with WebGL2, handles pointer interaction, live
// numbers and plots, keeps the state in the URL, and exposes window.rivulet for automation. The worker steps
// the scene with the WebGPU backend (web/js/gpu/) or the core; `?backend=webgpu|wasm` asks for one.
import GUI from '../vendor/lil-gui.esm.js';
import { Renderer } from './renderer.js';
import { colormapNames, colormapGradient, defaultColormap } from './colormaps.js';
import { buildParameterControls } from './controls.js';
import { Plots } from './plots.js';
import { parseQuery, formatQuery, valueText } from './url.js';
import { presetFor, presetKind, defaultScene } from './presets.js';

/// Displayable per-particle fields, in the order of rivulet::Field.
const FIELDS = [
  { name: 'density', unit: 'kg/m³' },
  { name: 'pressure', unit: 'Pa' },
  { name: 'speed', unit: 'm/s' },
  { name: 'divergence', unit: '1/s' },
  { name: 'neighbor_count', unit: 'neighbours' },
  { name: 'dynamic_pressure', unit: 'Pa' },
];
/// Fields whose auto range is centred (density on rest density, dynamic pressure on zero).
const CENTRED = new Set(['density', 'dynamic_pressure']);
/// The view styles per dimension (`view.style`; the renderer draws particles for a style its dimension lacks).
const STYLES = { 2: ['particles', 'continuous', 'liquid'], 3: ['particles', 'liquid'] };
const fieldIndex = (name) => Math.max(0, FIELDS.findIndex((f) => f.name === name));

const $ = (id) => document.getElementById(id);

class App {
  constructor() {
    this.query = parseQuery(location.search);
    const isolated = self.crossOriginIsolated === true && typeof SharedArrayBuffer === 'function';
    this.variant = this.query.build === 'single' || !isolated ? 'single' : 'threads';
    this.shared = this.variant === 'threads' && isolated;
    this.backendRequest = this.query.backend === 'wasm' ? 'wasm' : 'webgpu';
    this.backend = 'wasm';      // who steps the scene on screen (from the worker's 'loaded')
    this.adapter = '';
    this.notice = '';
    this.preset = 'small';      // which presets scenes open with (presetKind, once the worker named the adapter)
    this.pending = new Map();   // request id -> {resolve, reject}
    this.nextId = 1;
    this.generation = 0;        // of the scene on screen
    this.scene = null;          // info from the last 'loaded'
    this.sceneName = null;
    this.sceneTexts = new Map();
    this.overrides = new Map(); // effective --set overrides of the current scene (path -> text)
    this.values = {};
    this.view = { field: 'density', colormap: defaultColormap, style: 'particles', autoRange: true, lo: 0, hi: 1, points: 1 };
    this.run = { paused: false, stepsPerFrame: 0, speed: 1 };
    this.pointer = { mode: 'stir', radius: 0.05, strength: 50, drag: 40, tool3d: 'orbit' };
    this.numbers = { fps: 0, stepsPerSecond: 0, realTimeFactor: 0 };
    this.last = null;           // latest frame header values
    this.frame = null;          // frame buffer state
    this.outstanding = false;   // a frame request is with the worker
    this.arrived = null;        // a frame that arrived and waits for the next animation frame
    this.failedMessage = '';
    this.firstStep = null;
    this.ready = new Promise((resolve) => (this.firstStep = resolve));
    this.waiters = [];          // {generation, resolve} resolved when a frame of that generation has stepped
    this.frameTimes = new Float64Array(64);
    this.frameTimeIndex = 0;
    this.samples = [];          // {wall, step, time} for rates
    this.radiusTouched = false;
  }

  async start() {
    this.renderer = new Renderer($('view'));
    this.plots = new Plots($('plots'));
    this.applyViewQuery();
    this.worker = new Worker(new URL('./worker.js', import.meta.url));
    this.worker.onmessage = (e) => this.onMessage(e.data);
    this.worker.onerror = (e) => this.showError(`worker: ${e.message || 'failed to start'}`, true);
    const [scenes] = await Promise.all([
      fetch('scenes/index.json').then((r) => {
        if (!r.ok) throw new Error(`scenes/index.json: HTTP ${r.status}`);
        return r.json();
      }),
      this.request({ cmd: 'init', variant: this.variant, backend: this.backendRequest }, 'module'),
    ]);
    this.scenes = scenes;
    const adapter = { backend: this.backendRequest, adapter: this.module.adapter, software: this.module.adapterSoftware };
    try {
      this.preset = presetKind({ ...adapter, requested: this.query.preset });
    } catch (e) {
      this.query.preset = null;
      this.preset = presetKind(adapter);
      this.showError(e.message);
    }
    this.buildGui();
    this.bindPointer();
    window.addEventListener('resize', () => this.renderer.resize());
    // Keyboard: space pauses and resumes, "s" takes a single step, "r" resets.
    window.addEventListener('keydown', (e) => {
      const tag = e.target && e.target.tagName;
      if (tag === 'INPUT' || tag === 'SELECT' || tag === 'TEXTAREA' || e.ctrlKey || e.metaKey || e.altKey) return;
      if (e.key === ' ') {
        this.setLocal('run.paused', !this.run.paused);
        e.preventDefault();
      } else if (e.key === 's') this.step(1);
      else if (e.key === 'r') this.reset().catch((err) => this.showError(err.message));
    });
    requestAnimationFrame((t) => this.tick(t));
    const name = this.query.scene || defaultScene;
    try {
      await this.loadScene(name, this.query.overrides, { fromUrl: true });
    } catch (e) {
      this.showError(e.message);
      if (name !== defaultScene || this.query.overrides.size) await this.loadScene(defaultScene, new Map(), { fromUrl: true });
    }
  }

  // ---- worker messages --------------------------------------------------------------------------------------

  request(msg, replyCmd) {
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, replyCmd });
      if (replyCmd === 'module') this.moduleRequest = id;
      this.worker.postMessage({ ...msg, id });
    });
  }

  settle(id, error, value) {
    const p = this.pending.get(id);
    if (!p) return;
    this.pending.delete(id);
    if (error) p.reject(new Error(error));
    else p.resolve(value);
  }

  onMessage(msg) {
    if (msg instanceof ArrayBuffer) return this.onFrame(msg);
    if (typeof msg === 'number') return this.onFrame(null);
    switch (msg.cmd) {
      case 'module':
        this.module = msg;
        this.layout = msg.layout;
        // The header names the build as soon as it is known (updateNumbers keeps it, every 10th frame).
        $('build').textContent = msg.variant;
        $('build').dataset.variant = msg.variant;
        this.settle(this.moduleRequest, null, msg);
        break;
      case 'loaded':
        this.onLoaded(msg);
        break;
      case 'done':
      case 'scene':
      case 'export':
        this.settle(msg.id, null, msg);
        break;
      case 'set':
        this.settle(msg.id, msg.ok ? null : msg.error, msg);
        break;
      case 'failed':
        if (msg.generation === this.generation) {
          this.failedMessage = msg.message;
          this.showError(`The run stopped: ${msg.message}. Change a parameter or press reset.`);
        }
        break;
      case 'error':
        if (msg.id) this.settle(msg.id, msg.message);
        else this.showError(`${msg.where}: ${msg.message}`, true);
        break;
      default:
        console.warn('rivulet: unknown worker message', msg.cmd);
    }
  }

  onLoaded(info) {
    this.generation = info.generation;
    this.setBackend(info.backend, info.adapter, info.notice);
    this.scene = info;
    this.values = info.values;
    if (this.failedMessage) {
      this.failedMessage = '';
      this.hideError();
    }
    this.renderer.setScene(info);
    this.plots.clear(info.dimension);
    this.samples.length = 0;
    if (!this.radiusTouched) {
      const ext = Math.min(info.domain.max[0] - info.domain.min[0], info.domain.max[1] - info.domain.min[1]);
      this.pointer.radius = Number((0.12 * ext).toPrecision(2));
      this.pointerGui?.controllers.forEach((c) => c.updateDisplay());
    }
    this.paramControls?.update(info.values, info.dimension);
    this.styleController?.options(STYLES[info.dimension]).updateDisplay();
    this.tool3dController?.show(info.dimension === 3);
    this.allocateFrames(info.count, info.dimension);
    this.updateStaticNumbers();
    this.writeUrl();
  }

  /// Frame buffers for `count` particles (with headroom so small rebuilds need no new buffer).
  allocateFrames(count, dim) {
    const capacity = Math.ceil(count * 1.25) + 64;
    const bytes = this.layout.size * 8 + capacity * (dim + 1) * 4;
    if (this.shared) {
      const buffer = new SharedArrayBuffer(bytes);
      this.frame = { buffer, capacity, dim, ...this.views(buffer, capacity, dim) };
      this.worker.postMessage({ cmd: 'buffer', buffer, capacity });
      if (!this.outstanding) this.requestFrame();
    } else {
      this.frame = { capacity, dim, spare: new ArrayBuffer(bytes) };
      if (!this.outstanding) this.requestFrame();
    }
  }

  views(buffer, capacity, dim) {
    const hbytes = this.layout.size * 8;
    return {
      header: new Float64Array(buffer, 0, this.layout.size),
      positions: new Float32Array(buffer, hbytes, capacity * dim),
      field: new Float32Array(buffer, hbytes + capacity * dim * 4, capacity),
    };
  }

  requestFrame() {
    if (!this.frame) return;
    this.outstanding = true;
    if (this.shared) {
      this.worker.postMessage(0);
    } else {
      const buf = this.frame.spare;
      this.frame.spare = null;
      this.worker.postMessage(buf, [buf]);
    }
  }

  onFrame(buffer) {
    this.outstanding = false;
    if (this.shared) {
      this.arrived = this.frame;
    } else {
      const dimOk = buffer.byteLength === this.layout.size * 8 + this.frame.capacity * (this.frame.dim + 1) * 4;
      if (!dimOk) {
        // A buffer from before a rebuild: drop it and send the new one.
        this.requestFrame();
        return;
      }
      this.arrived = { buffer, ...this.views(buffer, this.frame.capacity, this.frame.dim) };
    }
  }

  // ---- the animation frame ----------------------------------------------------------------------------------

  tick(now) {
    requestAnimationFrame((t) => this.tick(t));
    this.frameTimes[this.frameTimeIndex++ % this.frameTimes.length] = now;
    const f = this.arrived;
    if (f) {
      this.arrived = null;
      const h = f.header, L = this.layout;
      const count = h[L.frameCount];
      if (h[L.generation] === this.generation && count > 0) {
        this.renderer.upload(f.positions, f.field, count);
        this.onHeader(h, now);
      }
      if (!this.shared) this.frame.spare = f.buffer;
      this.sendPointer();
      this.requestFrame();
    } else if (!this.outstanding && this.frame && (this.shared || this.frame.spare)) {
      this.requestFrame();
    }
    this.renderer.render();
    if (this.frameTimeIndex % 10 === 0) {
      this.updateNumbers(now);
      this.plots.redraw();
    }
  }

  onHeader(h, now) {
    const L = this.layout;
    const last = this.last || (this.last = {});
    last.time = h[L.time];
    last.step = h[L.step];
    last.dt = h[L.dt];
    last.particles = h[L.particles];
    last.densityErrorAvg = h[L.densityErrorAvg];
    last.densityErrorMax = h[L.densityErrorMax];
    last.kineticEnergy = h[L.kineticEnergy];
    last.potentialEnergy = h[L.potentialEnergy];
    last.maxSpeed = h[L.maxSpeed];
    last.solverIterations = h[L.solverIterations];
    last.fieldMin = h[L.fieldMin];
    last.fieldMax = h[L.fieldMax];
    if (this.view.autoRange && h[L.fieldId] === fieldIndex(this.view.field)) {
      this.view.lo = h[L.fieldLow];
      this.view.hi = h[L.fieldHigh];
      this.rangeGui?.forEach((c) => c.updateDisplay());
    }
    this.renderer.view.lo = this.view.lo;
    this.renderer.view.hi = this.view.hi;
    this.plots.push(last.time, last.densityErrorAvg, last.densityErrorMax, last.kineticEnergy, last.potentialEnergy);
    // Rates over the last second of wall time.
    const s = this.samples;
    if (s.length && last.step < s[s.length - 1].step) s.length = 0;
    if (!s.length || now - s[s.length - 1].wall >= 100) {
      s.push({ wall: now, step: last.step, time: last.time });
      while (s.length > 2 && now - s[1].wall >= 1000) s.shift();
    }
    if (s.length >= 2) {
      const a = s[0], b = s[s.length - 1];
      const dt = (b.wall - a.wall) / 1000;
      if (dt > 0) {
        this.numbers.stepsPerSecond = (b.step - a.step) / dt;
        this.numbers.realTimeFactor = (b.time - a.time) / dt;
      }
    }
    if (last.step >= 1) {
      this.firstStep();
      for (let i = this.waiters.length - 1; i >= 0; --i) {
        if (this.waiters[i].generation <= this.generation) {
          this.waiters[i].resolve();
          this.waiters.splice(i, 1);
        }
      }
    }
  }

  /// Resolves once a frame of the current scene generation with at least one step has been shown.
  stepped() {
    return new Promise((resolve) => this.waiters.push({ generation: this.generation, resolve }));
  }

  // ---- scenes and parameters --------------------------------------------------------------------------------

  async sceneText(name) {
    if (!this.sceneTexts.has(name)) {
      const r = await fetch(`scenes/${encodeURIComponent(name)}.json`);
      if (!r.ok) throw new Error(`scene "${name}" not found (HTTP ${r.status})`);
      this.sceneTexts.set(name, await r.text());
    }
    return this.sceneTexts.get(name);
  }

  /// Loads a shipped scene with the interactive presets and then `overrides` (Map path -> text).
  async loadScene(name, overrides = new Map(), { fromUrl = false } = {}) {
    if (!this.scenes.some((s) => s.name === name)) {
      throw new Error(`unknown scene "${name}"; shipped scenes: ${this.scenes.map((s) => s.name).join(', ')}`);
    }
    const text = await this.sceneText(name);
    const effective = new Map(Object.entries(presetFor(name, this.preset)));
    for (const [k, v] of overrides) effective.set(k, v);
    const list = [...effective].map(([k, v]) => `${k}=${v}`);
    await this.request({ cmd: 'load', name, text, overrides: list }, 'done');
    this.sceneName = name;
    this.overrides = effective;
    this.updateStaticNumbers();
    if (this.sceneController) {
      this.guiState.scene = name;
      this.sceneController.updateDisplay();
    }
    this.writeUrl();
    if (!fromUrl) this.hideError();
    await this.stepped();
  }

  /// Sets a core parameter (runtime ones without a reset) or a page setting (view.*, run.*, pointer.*).
  async set(path, value) {
    if (path.startsWith('view.') || path.startsWith('run.') || path.startsWith('pointer.')) {
      this.setLocal(path, value);
      return { ok: true, rebuilt: false };
    }
    if (path === 'scene') {
      await this.loadScene(String(value));
      return { ok: true, rebuilt: true };
    }
    const text = valueText(value);
    try {
      const r = await this.request({ cmd: 'set', path, value: text }, 'set');
      this.overrides.set(path, text);
      this.values = r.values;
      if (r.backend) this.setBackend(r.backend, this.adapter, r.notice);
      this.paramControls?.update(r.values, this.scene.dimension);
      this.writeUrl();
      this.hideError();
      return { ok: true, rebuilt: r.rebuilt };
    } catch (e) {
      this.showError(e.message);
      this.paramControls?.update(this.values, this.scene.dimension);
      throw e;
    }
  }

  setLocal(path, value) {
    const [group, key] = path.split('.', 2);
    if (group === 'view') {
      if (key === 'range') {
        if (value === 'auto') this.view.autoRange = true;
        else {
          const [lo, hi] = Array.isArray(value) ? value : String(value).split(',').map(Number);
          Object.assign(this.view, { autoRange: false, lo: Number(lo), hi: Number(hi) });
        }
      } else if (key === 'points') this.view.points = Number(value);
      else if (key === 'style') {
        if (!STYLES[2].includes(value)) throw new Error(`unknown view style "${value}" (valid: ${STYLES[2].join(', ')}; continuous is 2D only)`);
        this.view.style = value;
      }
      else if (key in this.view) this.view[key] = value;
      else throw new Error(`unknown view setting "${path}" (valid: view.field, view.colormap, view.style, view.range, view.points)`);
      if (key === 'field' && !FIELDS.some((f) => f.name === value)) {
        throw new Error(`unknown field "${value}" (valid: ${FIELDS.map((f) => f.name).join(', ')})`);
      }
      this.applyView();
    } else if (group === 'run') {
      if (!(key in this.run)) throw new Error(`unknown run setting "${path}" (valid: run.paused, run.stepsPerFrame, run.speed)`);
      this.run[key] = key === 'paused' ? !!value : Number(value);
      this.sendConfig();
    } else if (group === 'pointer') {
      if (!(key in this.pointer)) throw new Error(`unknown pointer setting "${path}"`);
      this.pointer[key] = typeof this.pointer[key] === 'number' ? Number(value) : value;
      if (key === 'radius') this.radiusTouched = true;
    }
    this.gui?.controllersRecursive().forEach((c) => c.updateDisplay());
    this.writeUrl();
  }

  applyViewQuery() {
    const v = this.query.view;
    if (v['view.field'] && FIELDS.some((f) => f.name === v['view.field'])) this.view.field = v['view.field'];
    if (v['view.colormap'] && colormapNames.includes(v['view.colormap'])) this.view.colormap = v['view.colormap'];
    if (STYLES[2].includes(v['view.style'])) this.view.style = v['view.style'];
    if (v['view.points']) this.view.points = Number(v['view.points']) || 1;
    if (v['view.range'] && v['view.range'] !== 'auto') {
      const [lo, hi] = v['view.range'].split(',').map(Number);
      if (Number.isFinite(lo) && Number.isFinite(hi)) Object.assign(this.view, { autoRange: false, lo, hi });
    }
    this.applyView();
  }

  applyView() {
    const r = this.renderer;
    r.setColormap(this.view.colormap);
    r.view.style = this.view.style;
    if (this.view.style !== 'particles' && !r.liquidAvailable) {
      this.flash(`the ${this.view.style} view needs float render targets (EXT_color_buffer_float), which this browser lacks: drawing particles`);
    }
    r.view.pointScale = this.view.points;
    r.view.lo = this.view.lo;
    r.view.hi = this.view.hi;
    this.sendConfig();
    this.updateLegend();
  }

  sendConfig() {
    this.worker?.postMessage({
      cmd: 'config',
      config: { paused: this.run.paused, field: fieldIndex(this.view.field), stepsPerFrame: this.run.stepsPerFrame, speed: this.run.speed },
    });
  }

  writeUrl() {
    if (!this.sceneName) return;
    const view = {};
    if (this.view.field !== 'density') view['view.field'] = this.view.field;
    if (this.view.colormap !== defaultColormap) view['view.colormap'] = this.view.colormap;
    if (this.view.style !== 'particles') view['view.style'] = this.view.style;
    if (!this.view.autoRange) view['view.range'] = `${this.view.lo},${this.view.hi}`;
    if (this.view.points !== 1) view['view.points'] = String(this.view.points);
    const q = formatQuery({ scene: this.sceneName, overrides: this.overrides, view, build: this.query.build, backend: this.query.backend,
                            preset: this.query.preset });
    history.replaceState(null, '', `${location.pathname}${q}`);
  }

  // ---- pointer ---------------------------------------------------------------------------------------------

  bindPointer() {
    const canvas = $('view');
    const p = (this.drag = { active: false, mode: null, x: 0, y: 0, world: [0, 0, 0], history: [], vel: [0, 0, 0], sent: false });
    const local = (e) => {
      const r = canvas.getBoundingClientRect();
      return [e.clientX - r.left, e.clientY - r.top];
    };
    canvas.addEventListener('pointerdown', (e) => {
      if (!this.scene) return;
      canvas.setPointerCapture(e.pointerId);
      const [x, y] = local(e);
      const is3d = this.scene.dimension === 3;
      const force = !is3d || (this.pointer.tool3d === 'pointer') !== e.shiftKey;
      p.mode = force && e.button === 0 ? 'force' : 'orbit';
      p.active = true;
      p.x = x;
      p.y = y;
      if (p.mode === 'force') {
        p.world = this.renderer.screenToWorld(x, y);
        p.history = [];
        p.vel = [0, 0, 0];
        p.dirty = true;
      }
      e.preventDefault();
    });
    canvas.addEventListener('pointermove', (e) => {
      if (!p.active) return;
      const [x, y] = local(e);
      if (p.mode === 'orbit') this.renderer.orbit(x - p.x, y - p.y);
      else {
        p.world = this.renderer.screenToWorld(x, y);
        p.dirty = true;
      }
      p.x = x;
      p.y = y;
    });
    const end = (e) => {
      if (!p.active) return;
      p.active = false;
      if (p.mode === 'force') {
        this.worker.postMessage({ cmd: 'pointer', active: false, x: 0, y: 0, z: 0, vx: 0, vy: 0, vz: 0, radius: 0, strength: 0, drag: 0 });
      }
      p.mode = null;
      try {
        canvas.releasePointerCapture(e.pointerId);
      } catch {
        /* already released */
      }
    };
    canvas.addEventListener('pointerup', end);
    canvas.addEventListener('pointercancel', end);
    canvas.addEventListener('wheel', (e) => {
      if (this.scene?.dimension !== 3) return;
      this.renderer.zoom(Math.exp(e.deltaY * 0.001));
      e.preventDefault();
    }, { passive: false });
  }

  /// Once per frame while dragging: the force at the pointer, moving with the pointer's velocity measured in
  /// simulated time (what the liquid experiences: if the simulation runs slower than real time, a drag is
  /// faster relative to the liquid), averaged over the last 20 ms of simulated time and capped at 5 m/s.
  sendPointer() {
    const p = this.drag;
    if (!p || !p.active || p.mode !== 'force') return;
    const simT = this.last ? this.last.time : 0;
    const h = p.history;
    if (h.length && simT < h[h.length - 1][0]) h.length = 0;
    if (!h.length || simT > h[h.length - 1][0]) h.push([simT, p.world[0], p.world[1], p.world[2]]);
    else h[h.length - 1] = [simT, p.world[0], p.world[1], p.world[2]];
    while (h.length > 2 && simT - h[1][0] >= 0.02) h.shift();
    const first = h[0], dts = simT - first[0];
    for (let k = 0; k < 3; ++k) p.vel[k] = dts > 0 ? Math.max(-5, Math.min(5, (p.world[k] - first[k + 1]) / dts)) : 0;
    const mode = this.pointer.mode;
    const strength = mode === 'push' ? this.pointer.strength : mode === 'pull' ? -this.pointer.strength : 0;
    this.worker.postMessage({
      cmd: 'pointer', active: true, x: p.world[0], y: p.world[1], z: p.world[2], vx: p.vel[0], vy: p.vel[1], vz: p.vel[2],
      radius: this.pointer.radius, strength, drag: this.pointer.drag,
    });
  }

  // ---- controls ---------------------------------------------------------------------------------------------

  buildGui() {
    const gui = (this.gui = new GUI({ container: $('panel'), title: 'Rivulet' }));
    if (window.matchMedia('(max-width: 700px)').matches) {
      gui.close();
      $('plots-box').classList.add('hidden');
    }
    const st = (this.guiState = { scene: this.query.scene || defaultScene });
    const sceneF = gui.addFolder('scene');
    const names = this.scenes.map((s) => s.name);
    this.sceneController = sceneF.add(st, 'scene', names).name('scene').onChange((name) => {
      this.loadScene(name).catch((e) => this.showError(e.message));
    });
    this.sceneController.domElement.title = this.scenes.map((s) => `${s.name}: ${s.description}`).join('\n');
    const actions = {
      pause: () => this.setLocal('run.paused', !this.run.paused),
      step: () => this.step(1),
      reset: () => this.reset(),
      screenshot: () => this.saveScreenshot(),
      csv: () => this.saveCsv(),
      sceneFile: () => this.saveScene(),
      link: () => navigator.clipboard?.writeText(location.href).then(() => this.flash('link copied'), () => this.flash(location.href)),
    };
    this.pauseController = sceneF.add(this.run, 'paused').name('pause').onChange(() => this.sendConfig());
    sceneF.add(actions, 'step').name('single step');
    sceneF.add(actions, 'reset').name('reset');
    sceneF.add(this.run, 'stepsPerFrame', 0, 200, 1).name('steps per frame (0: real time)').onChange(() => this.sendConfig());
    sceneF.add(this.run, 'speed', 0.05, 2, 0.05).name('pace (simulated s per s)').onChange(() => this.sendConfig());
    const viewF = gui.addFolder('view');
    viewF.add(this.view, 'field', FIELDS.map((f) => f.name)).name('colour by').onChange(() => this.applyView() || this.writeUrl());
    viewF.add(this.view, 'colormap', colormapNames).name('colour map').onChange(() => this.applyView() || this.writeUrl());
    this.styleController = viewF.add(this.view, 'style', STYLES[this.scene?.dimension || 2]).name('style')
      .onChange(() => this.applyView() || this.writeUrl());
    viewF.add(this.view, 'autoRange').name('auto range (5-99%; centred: 99%)').onChange(() => this.writeUrl());
    this.rangeGui = [
      viewF.add(this.view, 'lo').name('range min').decimals(4).onFinishChange(() => this.fixRange()),
      viewF.add(this.view, 'hi').name('range max').decimals(4).onFinishChange(() => this.fixRange()),
    ];
    viewF.add(this.view, 'points', 0.3, 3, 0.05).name('particle size').onChange(() => this.applyView() || this.writeUrl());
    const ptrF = (this.pointerGui = gui.addFolder('pointer (drag on the liquid)'));
    ptrF.add(this.pointer, 'mode', ['stir', 'push', 'pull']).name('mode');
    ptrF.add(this.pointer, 'radius', 0.005, 0.5, 0.005).name('radius (m)').onChange(() => (this.radiusTouched = true));
    ptrF.add(this.pointer, 'strength', 0, 500, 5).name('push/pull (m/s²)');
    ptrF.add(this.pointer, 'drag', 0, 100, 1).name('follow rate (1/s)');
    this.tool3dController = ptrF.add(this.pointer, 'tool3d', ['orbit', 'pointer']).name('3D drag (shift swaps)');
    ptrF.close();
    const params = gui.addFolder('parameters (from the core)');
    this.paramControls = buildParameterControls(params, this.module.parameters, this.module.solvers, (path, v) => this.set(path, v));
    const out = gui.addFolder('share and export');
    out.add(actions, 'link').name('copy link');
    out.add(actions, 'screenshot').name('save PNG');
    out.add(actions, 'csv').name('export CSV');
    out.add(actions, 'sceneFile').name('save scene JSON');
    out.close();
    $('plots-toggle').addEventListener('click', () => {
      $('plots-box').classList.toggle('hidden');
      this.plots.dirty = true;
    });
  }

  fixRange() {
    this.view.autoRange = false;
    this.gui.controllersRecursive().forEach((c) => c.updateDisplay());
    this.applyView();
    this.writeUrl();
  }

  step(n = 1) {
    this.setLocal('run.paused', true);
    this.worker.postMessage({ cmd: 'step', count: n });
  }

  async reset() {
    await this.request({ cmd: 'reset' }, 'done');
    this.hideError();
  }

  // ---- numbers, legend, messages ------------------------------------------------------------------------------

  updateNumbers(now) {
    const ft = this.frameTimes, n = Math.min(this.frameTimeIndex, ft.length);
    if (n >= 2) {
      const newest = ft[(this.frameTimeIndex - 1) % ft.length], oldest = ft[(this.frameTimeIndex - n) % ft.length];
      this.numbers.fps = newest > oldest ? ((n - 1) * 1000) / (newest - oldest) : 0;
    }
    const l = this.last;
    if (!l) return;
    const fmt = (x, d = 3) => (Number.isFinite(x) ? x.toPrecision(d) : '–');
    const rows = [
      ['build', this.module.variant === 'threads' ? `threads (${this.module.threads}) + SIMD` : 'single-threaded'],
      ['particles', `${l.particles | 0}`],
      ['step', `${l.step | 0}`],
      ['time', `${l.time.toFixed(3)} s`],
      ['dt', `${fmt(l.dt)} s`],
      ['fps', this.numbers.fps.toFixed(0)],
      ['steps/s', this.numbers.stepsPerSecond.toFixed(0)],
      ['real-time factor', this.run.paused ? 'paused' : this.numbers.realTimeFactor.toFixed(2)],
      ['density error', `${(l.densityErrorAvg * 100).toFixed(2)}% avg, ${(l.densityErrorMax * 100).toFixed(1)}% max`],
      ['energy', `${fmt(l.kineticEnergy + l.potentialEnergy, 4)} ${this.scene.dimension === 2 ? 'J/m' : 'J'}`],
    ];
    if (l.solverIterations > 0) rows.push(['solver iterations', `${l.solverIterations}`]);
    const el = $('numbers');
    if (!this.numberCells || this.numberCells.length !== rows.length) {
      el.textContent = '';
      this.numberCells = rows.map(([k]) => {
        const row = document.createElement('div');
        const a = document.createElement('span');
        const b = document.createElement('b');
        a.textContent = k;
        row.append(a, b);
        el.append(row);
        return b;
      });
    }
    rows.forEach(([, v], i) => {
      if (this.numberCells[i].textContent !== v) this.numberCells[i].textContent = v;
    });
    $('build').textContent = this.module.variant;
    $('build').dataset.variant = this.module.variant;
    this.updateLegend();
  }

  /// Shows who steps the scene in the badge and the reason for a fallback in the one-line notice.
  setBackend(backend, adapter, notice) {
    this.backend = backend;
    if (adapter) this.adapter = adapter;
    const el = $('backend');
    el.textContent = backend === 'webgpu' ? `WebGPU · ${this.adapter}` : 'WebAssembly';
    el.dataset.backend = backend;
    if (notice && notice !== this.notice) console.warn(`rivulet: ${notice}`);
    this.notice = notice || '';
    $('notice').textContent = this.notice;
    $('notice').classList.toggle('hidden', !this.notice);
  }

  updateStaticNumbers() {
    $('scene-name').textContent = this.sceneName ? `${this.sceneName} · ${this.scene.solver}` : '';
    $('scene-desc').textContent = this.scene.description;
  }

  updateLegend() {
    const f = FIELDS[fieldIndex(this.view.field)];
    $('legend-name').textContent = `${f.name.replaceAll('_', ' ')} (${f.unit})`;
    $('legend-bar').style.background = colormapGradient(this.view.colormap);
    const fmt = (x) => (Math.abs(x) >= 1e4 || (Math.abs(x) < 1e-2 && x !== 0) ? x.toExponential(2) : x.toPrecision(4));
    $('legend-lo').textContent = fmt(this.view.lo);
    $('legend-hi').textContent = fmt(this.view.hi);
    const centre = f.name === 'density' ? 'auto, centred on ρ₀' : 'auto, centred on 0';
    $('legend-mode').textContent = !this.view.autoRange ? 'fixed range' : CENTRED.has(f.name) ? centre : 'auto range';
  }

  showError(message, unexpected = false) {
    const el = $('error');
    el.textContent = message;
    el.classList.remove('hidden');
    if (unexpected) console.error(`rivulet: ${message}`);
    else console.warn(`rivulet: ${message}`);
  }

  hideError() {
    if (this.failedMessage) return;
    $('error').classList.add('hidden');
  }

  flash(text) {
    const el = $('flash');
    el.textContent = text;
    el.classList.remove('hidden');
    clearTimeout(this.flashTimer);
    this.flashTimer = setTimeout(() => el.classList.add('hidden'), 1800);
  }

  // ---- export -----------------------------------------------------------------------------------------------

  download(blob, name) {
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = name;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  }

  /// The picture with its legend, as a PNG blob.
  async screenshot() {
    this.renderer.render();
    const src = $('view');
    const c = document.createElement('canvas');
    c.width = src.width;
    c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const dpr = this.renderer.dpr || 1;
    const f = FIELDS[fieldIndex(this.view.field)];
    const x = 16 * dpr, y = c.height - 56 * dpr, w = 220 * dpr, bh = 12 * dpr;
    const grad = g.createLinearGradient(x, 0, x + w, 0);
    const table = (await import('./colormaps.js')).colormapTable(this.view.colormap);
    for (let s = 0; s <= 16; ++s) {
      const i = Math.round((s / 16) * 255) * 4;
      grad.addColorStop(s / 16, `rgb(${table[i]},${table[i + 1]},${table[i + 2]})`);
    }
    g.fillStyle = grad;
    g.fillRect(x, y, w, bh);
    g.fillStyle = '#e8eaf0';
    g.font = `${12 * dpr}px sans-serif`;
    g.fillText(`${f.name.replace('_', ' ')} (${f.unit})   ${this.sceneName}, t = ${this.last?.time.toFixed(3) ?? 0} s`, x, y - 6 * dpr);
    g.fillText($('legend-lo').textContent, x, y + bh + 14 * dpr);
    const hiText = $('legend-hi').textContent;
    g.fillText(hiText, x + w - g.measureText(hiText).width, y + bh + 14 * dpr);
    return new Promise((resolve) => c.toBlob(resolve, 'image/png'));
  }

  async saveScreenshot() {
    const blob = await this.screenshot();
    this.download(blob, `rivulet_${this.sceneName}_t${(this.last?.time ?? 0).toFixed(3)}.png`);
  }

  async csv() {
    const r = await this.request({ cmd: 'export', format: 'csv' }, 'export');
    return r;
  }

  async saveCsv() {
    const r = await this.csv();
    this.download(new Blob([r.text], { type: 'text/csv' }), `rivulet_${this.sceneName}_t${r.time.toFixed(3)}.csv`);
  }

  async saveScene() {
    const r = await this.request({ cmd: 'scene' }, 'scene');
    this.download(new Blob([r.text], { type: 'application/json' }), `${this.sceneName}_web.json`);
  }

  /// window.rivulet.stats().
  stats() {
    const l = this.last || {};
    return {
      scene: this.sceneName,
      solver: this.values['solver.name'] ?? null,
      build: this.module?.variant ?? this.variant,
      backend: this.backend,
      adapter: this.backend === 'webgpu' ? this.adapter : '',
      notice: this.notice,
      preset: this.preset,
      threads: this.module?.threads ?? 1,
      crossOriginIsolated: self.crossOriginIsolated === true,
      particles: l.particles ?? 0,
      step: l.step ?? 0,
      time: l.time ?? 0,
      dt: l.dt ?? 0,
      fps: this.numbers.fps,
      stepsPerSecond: this.numbers.stepsPerSecond,
      realTimeFactor: this.numbers.realTimeFactor,
      densityErrorAvg: l.densityErrorAvg ?? 0,
      densityErrorMax: l.densityErrorMax ?? 0,
      kineticEnergy: l.kineticEnergy ?? 0,
      potentialEnergy: l.potentialEnergy ?? 0,
      maxSpeed: l.maxSpeed ?? 0,
      solverIterations: l.solverIterations ?? 0,
      field: this.view.field,
      fieldMin: l.fieldMin ?? 0,
      fieldMax: l.fieldMax ?? 0,
      colormap: this.view.colormap,
      style: this.view.style,
      paused: this.run.paused,
      failed: this.failedMessage || null,
      dimension: this.scene?.dimension ?? 0,
    };
  }
}

const app = new App();
const api = {
  /// Resolves once the first simulation step has been drawn.
  ready: app.ready,
  stats: () => app.stats(),
  set: (path, value) => app.set(path, value),
  load: (name) => app.loadScene(name),
  pause: () => app.setLocal('run.paused', true),
  resume: () => app.setLocal('run.paused', false),
  step: (n = 1) => app.step(n),
  reset: () => app.reset(),
  /// Current parameter values {path: value}.
  values: () => ({ ...app.values }),
  /// The shipped scenes [{name, description, dimension}].
  scenes: () => app.scenes.slice(),
  /// Registered solvers [{name, description}].
  solvers: () => app.module.solvers.slice(),
  /// The core's parameter declarations.
  parameters: () => app.module.parameters,
  /// Current particles {dimension, count, time, positions, velocities, densities, pressures, ids}.
  particles: () => app.request({ cmd: 'export', format: 'arrays' }, 'export'),
  /// Current particles as CSV text (the CLI's frame format).
  csv: () => app.csv().then((r) => r.text),
  /// The effective scene (with all overrides) as JSON text the CLI can run.
  sceneJson: () => app.request({ cmd: 'scene' }, 'scene').then((r) => r.text),
  /// PNG of the view with its legend, as a data URL.
  screenshot: () => app.screenshot().then((b) => new Promise((resolve) => {
    const r = new FileReader();
    r.onload = () => resolve(r.result);
    r.readAsDataURL(b);
  })),
  /// World coordinates of a point in CSS pixels of the canvas.
  toWorld: (x, y) => app.renderer.screenToWorld(x, y),
  /// CSS-pixel position on the canvas of a world point (2D).
  toScreen: (x, y) => {
    const r = app.renderer;
    r.layout2d();
    const nx = x * r.xform[0] + r.xform[2], ny = y * r.xform[1] + r.xform[3];
    return [((nx + 1) / 2) * (r.canvas.width / r.dpr), ((1 - ny) / 2) * (r.canvas.height / r.dpr)];
  },
  url: () => location.href,
};
window.rivulet = api;
app.start().catch((e) => app.showError(e.message || String(e), true));
