// The simulation worker: owns one WebSimulation (the C++ core through embind) and answers the main thread.
// A classic worker, because the Emscripten module (MODULARIZE, not ES6) is loaded with importScripts.
//
// The WebGPU backend (web/js/gpu/, imported on demand) steps the scene instead of the core when the page
// asks for it, an adapter exists and the definition uses only what the GPU path runs; the core still loads,
// validates and samples every scene and builds the initial state.
//
// Protocol (main -> worker): {cmd: 'init', variant, backend} first, then 'load', 'set', 'reset', 'config', 'pointer',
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
let gpuModule = null;  // web/js/gpu/backend.js once imported
let gpuDevice = null;  // {device, adapterName, software} or {reason}
let gpuSim = null;     // the GpuSimulation stepping the present scene, or null (the core steps)
let backendNotice = '';
let gpuPointer = null; // the pointer arguments while the GPU steps
let gpuMsPerStep = 2;  // measured wall time per GPU step, for the real-time pace
let gpuRange = null;   // {min, max, lo, hi, field} of the displayed field: a sample every few frames and at a field change
let gpuFrames = 0;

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
    backend: gpuSim ? 'webgpu' : 'wasm',
    adapter: gpuSim ? gpuDevice.adapterName : '',
    notice: backendNotice,
  };
}

/// The setup and arrays the GPU backend starts from: the core's present state.
function gpuArrays(setup) {
  const startPressures = sim.startPressuresPtr();  // first: it may grow the heap
  const heap = M.HEAPU8.buffer, n = setup.count, nb = setup.boundaryCount, dim = setup.dimension;
  const model = (k) => {
    const ptr = sim.boundaryModelPtr(k);
    return ptr ? new Float32Array(heap, ptr, nb) : new Float32Array(nb);
  };
  return {
    positions: new Float32Array(heap, sim.positionsPtr(), n * dim),
    velocities: new Float32Array(heap, sim.velocitiesPtr(), n * dim),
    densities: new Float32Array(heap, sim.densitiesPtr(), n),
    ids: new Uint32Array(heap, sim.idsPtr(), n),
    startPressures: new Float32Array(heap, startPressures, n),
    boundary: new Float32Array(heap, sim.boundaryPtr(), nb * dim),
    volume: model(0), restFluidPart: model(1), gain: model(2), hydrostaticOffset: model(3),
  };
}

/// Chooses who steps the present definition: the GPU when it was asked for, has a device and runs every
/// option in use; else the core, with a one-line notice saying why. `fresh`: the core's state is where the
/// GPU must start (a load, reset or rebuild, or the GPU did not step yet).
function chooseBackend(fresh) {
  if (!gpuModule) return;
  const setup = JSON.parse(sim.gpuSetupJson());
  if (!gpuDevice.device) {
    backendNotice = `WebGPU: ${gpuDevice.reason}; running on WebAssembly`;
    return;
  }
  const missing = gpuModule.unsupported(setup);
  if (missing) {
    if (gpuSim) {
      // The core has not stepped while the GPU did: it restarts from the definition.
      gpuSim.destroy();
      gpuSim = null;
      sim.reset();
      backendNotice = `WebGPU runs WCSPH, PBF and DFSPH so far; ${missing}: restarted on WebAssembly`;
      return 'restarted';
    }
    backendNotice = `WebGPU runs WCSPH, PBF and DFSPH so far; ${missing}: running on WebAssembly`;
    return;
  }
  backendNotice = '';
  if (gpuSim && !fresh) {
    gpuSim.setConstants(setup);
    gpuSim.setBoundary(gpuArrays(setup));
    return;
  }
  if (gpuSim) gpuSim.destroy();
  gpuSim = new gpuModule.GpuSimulation(gpuDevice.device, setup, gpuArrays(setup));
  gpuRange = null;
  if (gpuPointer) gpuSim.setPointer(...gpuPointer);
  return 'started';
}

function loaded(transfer = true, choose = true) {
  if (choose) chooseBackend(true);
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

/// The GPU's frame: steps for this frame (real-time pace from the measured time per step, or a fixed
/// number), then one readback of the stats, the dt log and the frame into `hdr`, `positions`, `field`.
async function gpuFrame(hdr, positions, field, capacity) {
  const now = performance.now();
  const elapsed = lastRequest ? Math.min(now - lastRequest, 100) : 1000 / 60;
  lastRequest = now;
  let steps = 0;
  if (singleSteps > 0) {
    steps = singleSteps;
    singleSteps = 0;
  } else if (!config.paused) {
    if (config.stepsPerFrame > 0) steps = config.stepsPerFrame;
    else {
      const budget = Math.max(4, Math.min(config.maxBudgetMs, elapsed * 0.85));
      const wanted = (Math.min(elapsed, 50) / 1000) * config.speed;
      const dt = gpuSim.lastDt > 0 ? gpuSim.lastDt : gpuSim.setup.solver.dtMax;
      steps = Math.max(1, Math.min(Math.ceil(wanted / Math.min(dt, gpuSim.setup.solver.dtMax)), Math.floor(budget / gpuMsPerStep)));
    }
  }
  const g = gpuSim;
  const start = performance.now();
  const r = await g.run(steps, config.field);
  if (g !== gpuSim) return false;  // the scene changed meanwhile
  const ms = performance.now() - start;
  if (r.steps > 0) gpuMsPerStep = 0.7 * gpuMsPerStep + 0.3 * (ms / r.steps);
  const n = g.n, dim = g.dim, vals = r.packed.subarray(n * dim);
  if (config.field === 5) dynamicPressure(r.packed, n, dim);
  if (!gpuRange || gpuRange.field !== config.field || ++gpuFrames % 8 === 0) {
    gpuRange = { ...fieldRange(vals, config.field, g.setup.restDensity), field: config.field };
  }
  hdr.fill(0);
  hdr[layout.time] = r.time;
  hdr[layout.step] = r.step;
  hdr[layout.dt] = r.dt;
  hdr[layout.particles] = n;
  hdr[layout.densityErrorAvg] = r.stats.densityErrorAvg;
  hdr[layout.densityErrorMax] = r.stats.densityErrorMax;
  hdr[layout.kineticEnergy] = r.stats.kineticEnergy;
  hdr[layout.potentialEnergy] = r.stats.potentialEnergy;
  hdr[layout.maxSpeed] = r.stats.maxSpeed;
  hdr[layout.fieldMin] = gpuRange.min;
  hdr[layout.fieldMax] = gpuRange.max;
  hdr[layout.fieldLow] = gpuRange.lo;
  hdr[layout.fieldHigh] = gpuRange.hi;
  hdr[layout.fieldId] = config.field;
  hdr[layout.stepsDone] = r.steps;
  hdr[layout.advanceMs] = ms;
  if (r.iterations) hdr[layout.solverIterations] = r.iterations.most;  // the batch's most: PBF, DFSPH's density solve
  hdr[layout.failed] = r.failure ? 1 : 0;
  hdr[layout.dimension] = dim;
  hdr[layout.generation] = generation;
  hdr[layout.sequence] = ++sequence;
  if (r.failure && !failedReported) {
    failedReported = true;
    post({ cmd: 'failed', generation, message: r.failure });
  }
  if (n > capacity || positions.length < n * dim) {
    hdr[layout.frameCount] = 0;
    return false;
  }
  hdr[layout.frameCount] = n;
  positions.set(r.packed.subarray(0, n * dim));
  field.set(vals);
  return true;
}

/// Field::dynamic_pressure of a GPU frame, by the core's rule (WebSimulation::dynamicPressureInPlace): the
/// packed frame's pressures (after its positions) become p - rho0 |g| depth below the local free surface.
function dynamicPressure(packed, n, dim) {
  const ptr = sim.frameScratchPtr(packed.length);
  new Float32Array(M.HEAPU8.buffer, ptr, packed.length).set(packed);
  sim.dynamicPressureInPlace(ptr, ptr + n * dim * 4, n);
  packed.set(new Float32Array(M.HEAPU8.buffer, ptr + n * dim * 4, n), n * dim);
}

/// The page's auto range from a sample of at most 4096 values (prepare_frame's rule in bindings.cpp: 5th
/// to 99th percentile; density centred on rest density, its half-width the 99th percentile of the
/// compression; dynamic pressure centred on zero).
function fieldRange(vals, fieldId, rho0) {
  const n = vals.length, stride = Math.max(1, Math.floor(n / 4096));
  const sample = [];
  let min = Infinity, max = -Infinity;
  for (let i = 0; i < n; i += stride) {
    const v = vals[i];
    if (!Number.isFinite(v)) continue;
    sample.push(v);
    if (v < min) min = v;
    if (v > max) max = v;
  }
  if (!sample.length) return { min: 0, max: 0, lo: 0, hi: 0 };
  const centred = fieldId === 0 || fieldId === 5;
  if (centred) {
    const c = fieldId === 0 ? rho0 : 0;
    const w = sample.filter((v) => fieldId !== 0 || v > c).map((v) => Math.abs(v - c)).sort((a, b) => a - b);
    const half = w.length ? w[w.length - 1 - Math.floor(w.length / 100)] : Math.max(Math.abs(max - c), Math.abs(min - c));
    return { min, max, lo: c - half, hi: c + half };
  }
  sample.sort((a, b) => a - b);
  return { min, max, lo: sample[Math.floor(sample.length / 20)], hi: sample[sample.length - 1 - Math.floor(sample.length / 100)] };
}

async function onFrameRequest(data) {
  if (gpuSim) {
    try {
      if (typeof data === 'number') {
        if (shared) await gpuFrame(shared.header, shared.positions, shared.field, shared.capacity);
        post(data);
      } else {
        const v = frameViews(data);
        await gpuFrame(v.header, v.positions, v.field, v.capacity);
        post(data, [data]);
      }
    } catch (e) {
      fail('step', e);
      if (typeof data === 'number') post(data);
      else post(data, [data]);
    }
    return;
  }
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
  if (msg.backend === 'webgpu') {
    try {
      gpuModule = await import('./gpu/backend.js');
      gpuDevice = await gpuModule.openDevice();
    } catch (e) {
      gpuModule = null;
      backendNotice = `WebGPU: ${e.message || e}; running on WebAssembly`;
    }
  }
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
    adapter: gpuDevice && gpuDevice.device ? gpuDevice.adapterName : '',
    adapterSoftware: Boolean(gpuDevice && gpuDevice.software),
  });
}

// Messages are handled one at a time, in order: a GPU frame awaits its readback, and a load or set must not
// run in the middle of it.
let queue = Promise.resolve();
self.onmessage = (e) => {
  const msg = e.data;
  queue = queue.then(() => handle(msg));
};

async function handle(msg) {
  if (typeof msg === 'number' || msg instanceof ArrayBuffer) {
    await onFrameRequest(msg);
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
        let rebuilt = r.rebuilt;
        if (r.ok && r.rebuilt) loaded();
        else if (r.ok && chooseBackend(!gpuSim)) {
          loaded(true, false); // the stepper changed: the page takes the new scene info (and a restarted state)
          rebuilt = true;
        }
        post({ cmd: 'set', id: msg.id, ok: r.ok, rebuilt, error: r.error, values: JSON.parse(sim.valuesJson()),
               backend: gpuSim ? 'webgpu' : 'wasm', notice: backendNotice });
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
        gpuPointer = msg.active ? [true, [msg.x, msg.y, msg.z], [msg.vx, msg.vy, msg.vz], msg.radius, msg.strength, msg.drag] : null;
        if (gpuSim) gpuSim.setPointer(...(gpuPointer || [false, [0, 0, 0], [0, 0, 0], 0, 0, 0]));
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
        post(gpuSim ? exportArrays(msg, await gpuSim.particles()) : exportData(msg), []);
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
}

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
  return exportArrays(msg, { dimension: dim, count: n, time: sim.time(), positions: pos, velocities: vel, densities: rho, pressures: p, ids });
}

/// An export reply from particle arrays (the core's or the GPU's).
function exportArrays(msg, a) {
  const { dimension: dim, count: n, positions: pos, velocities: vel, densities: rho, pressures: p, ids } = a;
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
    return { cmd: 'export', id: msg.id, format: 'csv', text: lines.join('\n') + '\n', time: a.time };
  }
  return { cmd: 'export', id: msg.id, format: 'arrays', dimension: dim, count: n, time: a.time,
           positions: pos, velocities: vel, densities: rho, pressures: p, ids };
}
