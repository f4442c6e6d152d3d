// The simulation worker: owns one WebSimulation (the C++ core through embind) and answers the main thread.
// A classic worker, because the Emscripten module (MODULARIZE, not ES6) is loaded with importScripts.
//
// Protocol (main -> worker): {cmd: 'init', variant} first, then 'load', 'set', 'reset', 'config', 'pointer',
// 'step', 'export', 'buffer'; and frame requests: an ArrayBuffer (transferred; the reply transfers it back)
// or, when the page is cross-origin isolated, a number (the frame lives in a SharedArrayBuffer sent once with
// {cmd: 'buffer'}). A frame is [header: layout.size doubles][positions: capacity*dim f32][field: capacity f32].
// Per frame the worker copies positions and the field once out of typed-array views on wasm memory; there is
// no per-particle JavaScript and no allocation in the steady state.
'use strict';

let M = null;          // the Emscripten module
let sim = null;        // its WebSimulation
let layout = null;     // header slot indices (from the C++ side)
let generation = 0;    // bumped on every load and rebuild
let sequence = 0;
let failedReported = false;
let lastRequest = 0;
const config = { paused: false, field: 0, stepsPerFrame: 0, speed: 1, maxBudgetMs: 40 };
let singleSteps = 0;
let shared = null;     // {buffer, header, positions, field, capacity} when frames live in a SharedArrayBuffer

// Cached views on wasm memory, keyed by address, so a steady state creates no garbage. The core may
// alternate between two position arrays (it re-sorts particles), hence a few entries.
const viewCache = [];
function f32View(ptr, length) {
  const buffer = M.HEAPU8.buffer;
  for (const v of viewCache) {
    if (v.ptr === ptr && v.length === length && v.buffer === buffer) return v.view;
  }
  const entry = { ptr, length, buffer, view: new Float32Array(buffer, ptr, length) };
  viewCache.unshift(entry);
  if (viewCache.length > 6) viewCache.pop();
  return entry.view;
}
let headerView = null;
function header() {
  if (!headerView || headerView.buffer !== M.HEAPU8.buffer) {
    headerView = new Float64Array(M.HEAPU8.buffer, sim.headerPtr(), sim.headerSize());
  }
  return headerView;
}

function post(msg, transfer) {
  self.postMessage(msg, transfer || []);
}

function fail(where, e) {
  post({ cmd: 'error', where, message: e && e.message ? e.message : String(e) });
}

function sceneInfo() {
  const dim = sim.dimension();
  const nb = sim.boundaryCount();
  const boundary = new Float32Array(nb * dim);
  if (nb > 0) boundary.set(new Float32Array(M.HEAPU8.buffer, sim.boundaryPtr(), nb * dim));
  return {
    cmd: 'loaded',
    generation,
    dimension: dim,
    count: sim.count(),
    boundaryCount: nb,
    boundary,
    supportRadius: sim.supportRadius(),
    spacing: sim.particleSpacing(),
    domain: JSON.parse(sim.domainJson()),
    description: sim.description(),
    solver: sim.solver(),
    values: JSON.parse(sim.valuesJson()),
    memoryBytes: sim.memoryBytes(),
  };
}

function loaded(transfer = true) {
  generation += 1;
  failedReported = false;
  viewCache.length = 0;
  headerView = null;
  const info = sceneInfo();
  post(info, transfer ? [info.boundary.buffer] : []);
}

/// Steps for this frame: real-time pace (simulated time follows wall time, within a wall budget) or a fixed
/// number of steps per frame.
function stepFrame() {
  const now = performance.now();
  const elapsed = lastRequest ? Math.min(now - lastRequest, 100) : 1000 / 60;
  lastRequest = now;
  if (!sim || !sim.loaded()) return;
  if (singleSteps > 0) {
    sim.stepN(singleSteps);
    singleSteps = 0;
  } else if (!config.paused) {
    if (config.stepsPerFrame > 0) {
      sim.stepN(config.stepsPerFrame);
    } else {
      const target = sim.time() + (Math.min(elapsed, 50) / 1000) * config.speed;
      const budget = Math.max(4, Math.min(config.maxBudgetMs, elapsed * 0.85));
      sim.advance(target, budget, 1000000);
    }
  }
  sim.prepareFrame(config.field);
  if (!failedReported && sim.error()) {
    failedReported = true;
    post({ cmd: 'failed', generation, message: sim.error() });
  }
}

/// Fills a frame (header + positions + field) from wasm memory; returns false when it does not fit.
function fillFrame(hdr, positions, field, capacity) {
  const h = header();
  hdr.set(h);
  const n = sim.loaded() ? sim.count() : 0;
  const dim = sim.loaded() ? sim.dimension() : 2;
  hdr[layout.generation] = generation;
  hdr[layout.sequence] = ++sequence;
  if (n > capacity || positions.length < n * dim) {
    hdr[layout.frameCount] = 0;
    return false;
  }
  hdr[layout.frameCount] = n;
  if (n > 0) {
    positions.set(f32View(sim.positionsPtr(), n * dim));
    field.set(f32View(sim.fieldPtr(), n));
  }
  return true;
}

// Views on a transferred frame buffer; recreated only when the buffer object changes (once per frame in
// transfer mode, which is the price of transferring).
function frameViews(buffer) {
  const hbytes = layout.size * 8;
  const floats = (buffer.byteLength - hbytes) / 4;
  // capacity c with c*dim + c = floats; dim from the current scene
  const dim = sim && sim.loaded() ? sim.dimension() : 2;
  const capacity = Math.floor(floats / (dim + 1));
  return {
    header: new Float64Array(buffer, 0, layout.size),
    positions: new Float32Array(buffer, hbytes, capacity * dim),
    field: new Float32Array(buffer, hbytes + capacity * dim * 4, capacity),
    capacity,
  };
}

function onFrameRequest(data) {
  try {
    stepFrame();
  } catch (e) {
    fail('step', e);
  }
  if (typeof data === 'number') {
    if (shared && sim) fillFrame(shared.header, shared.positions, shared.field, shared.capacity);
    post(data);
  } else {
    if (sim) {
      const v = frameViews(data);
      fillFrame(v.header, v.positions, v.field, v.capacity);
    }
    post(data, [data]);
  }
}

async function init(msg) {
  const base = new URL('../wasm/', self.location.href).href;
  const script = `${base}rivulet-${msg.variant}.js`;
  importScripts(script);
  M = await self.createRivulet({
    locateFile: (path) => base + path,
    mainScriptUrlOrBlob: script,
    print: (t) => console.log(t),
    printErr: (t) => console.warn(t),
  });
  sim = new M.WebSimulation();
  layout = JSON.parse(M.headerLayoutJson());
  post({
    cmd: 'module',
    variant: M.buildVariant(),
    version: M.version(),
    threads: sim.threadCount(),
    parameters: JSON.parse(M.parametersJson()),
    solvers: JSON.parse(M.solversJson()),
    layout,
  });
}

self.onmessage = async (e) => {
  const msg = e.data;
  if (typeof msg === 'number' || msg instanceof ArrayBuffer) {
    onFrameRequest(msg);
    return;
  }
  try {
    switch (msg.cmd) {
      case 'init':
        await init(msg);
        break;
      case 'load': {
        const err = sim.load(msg.text, `${msg.name}.json`, (msg.overrides || []).join('\n'));
        if (err) post({ cmd: 'error', where: 'load', id: msg.id, message: err });
        else {
          loaded();
          post({ cmd: 'done', id: msg.id });
        }
        break;
      }
      case 'set': {
        const r = JSON.parse(sim.set(msg.path, msg.value));
        if (r.ok && r.rebuilt) loaded();
        post({ cmd: 'set', id: msg.id, ok: r.ok, rebuilt: r.rebuilt, error: r.error, values: JSON.parse(sim.valuesJson()) });
        break;
      }
      case 'reset': {
        const err = sim.reset();
        if (err) post({ cmd: 'error', where: 'reset', id: msg.id, message: err });
        else {
          loaded();
          post({ cmd: 'done', id: msg.id });
        }
        break;
      }
      case 'config':
        Object.assign(config, msg.config);
        break;
      case 'step':
        singleSteps += msg.count || 1;
        break;
      case 'pointer':
        sim.setPointer(!!msg.active, msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz, msg.radius, msg.strength, msg.drag);
        break;
      case 'buffer': {
        const dim = sim.dimension();
        const hbytes = layout.size * 8;
        const capacity = msg.capacity;
        shared = {
          header: new Float64Array(msg.buffer, 0, layout.size),
          positions: new Float32Array(msg.buffer, hbytes, capacity * dim),
          field: new Float32Array(msg.buffer, hbytes + capacity * dim * 4, capacity),
          capacity,
        };
        break;
      }
      case 'export':
        post(exportData(msg), []);
        break;
      case 'scene':
        post({ cmd: 'scene', id: msg.id, text: sim.sceneJson() });
        break;
      default:
        fail('protocol', `unknown command "${msg.cmd}"`);
    }
  } catch (err) {
    fail(msg.cmd, err);
  }
};

/// Current particles, as CSV text (the CLI's frame format) or as arrays (for tests and tools).
function exportData(msg) {
  const n = sim.count();
  const dim = sim.dimension();
  const heap = M.HEAPU8.buffer;
  const pos = new Float32Array(heap, sim.positionsPtr(), n * dim).slice();
  const vel = new Float32Array(heap, sim.velocitiesPtr(), n * dim).slice();
  const rho = new Float32Array(heap, sim.densitiesPtr(), n).slice();
  const p = new Float32Array(heap, sim.pressuresPtr(), n).slice();
  const ids = new Uint32Array(heap, sim.idsPtr(), n).slice();
  if (msg.format === 'csv') {
    const names = dim === 2 ? 'x,y,vx,vy,density,pressure' : 'x,y,z,vx,vy,vz,density,pressure';
    const lines = [names];
    // The CLI writes frames in particle-id order; do the same so files compare line by line.
    const order = new Uint32Array(n);
    for (let i = 0; i < n; ++i) order[ids[i]] = i;
    for (let k = 0; k < n; ++k) {
      const i = order[k];
      const row = [];
      for (let d = 0; d < dim; ++d) row.push(pos[i * dim + d]);
      for (let d = 0; d < dim; ++d) row.push(vel[i * dim + d]);
      row.push(rho[i], p[i]);
      lines.push(row.join(','));
    }
    return { cmd: 'export', id: msg.id, format: 'csv', text: lines.join('\n') + '\n', time: sim.time() };
  }
  return { cmd: 'export', id: msg.id, format: 'arrays', dimension: dim, count: n, time: sim.time(),
           positions: pos, velocities: vel, densities: rho, pressures: p, ids };
}
