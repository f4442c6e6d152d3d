// The WebGPU compute backend: steps a scene that the C++ core (WebAssembly) loaded, validated and sampled,
// with the particles on the GPU. The core's gpuSetupJson() gives every constant and the initial state; the
// GPU runs the grid sort, the WCSPH, PBF or DFSPH passes and the diagnostics; one readback per batch (one
// animation frame) brings back the dt log, the stats, the iterative solvers' iteration counts and the frame to
// draw.
//
//     const gpu = await openDevice();
//     const why = unsupported(setup);                      // "" when the GPU path runs this definition
//     const g = new GpuSimulation(gpu.device, setup, arrays);
//     const frame = await g.run(40, fieldId);              // steps, then {steps, time, stats, packed, failure}
import { WG, MAX_BATCH, P, VISCOSITY, encodeDispatches } from './common.js';
import { GridSort } from './grid.js';
import { WcsphPasses, FAILURE } from './wcsph.js';
import { PbfPasses, SOLVE_BYTES } from './pbf.js';
import { DfsphPasses, DFSPH_SOLVE_BYTES, DFSPH_BATCH_OFFSET } from './dfsph.js';
import { StatsPasses, GPU_FIELDS } from './stats.js';
import { SurfaceTensionPasses } from './surface_tension.js';
import { XsphPass } from './xsph.js';

export { openDevice } from './device.js';
export { GPU_FIELDS };

/// What the GPU path does not run for a definition (setup from gpuSetupJson()), as one phrase, or "".
export function unsupported(setup) {
  const missing = [];
  const solver = setup.solver.name, wcsph = solver === 'wcsph', dfsph = solver === 'dfsph';
  if (!wcsph && !dfsph && solver !== 'pbf') missing.push(`solver ${solver}`);
  if (dfsph && setup.solver.pressureGradient !== 'symmetric') missing.push(`solver.pressure_gradient = ${setup.solver.pressureGradient}`);
  if (wcsph && !setup.wallDensity) missing.push('walls without their own density');
  return missing.join(', ');
}

const STATE_BYTES = 32, STATS_BYTES = 32, LOG_BYTES = MAX_BATCH * 4;

/// One scene on the GPU. `arrays`: positions, velocities (count * dim), densities, ids, startPressures
/// (count; the core's Simulation::start_pressures, for DFSPH), boundary positions (boundaryCount * dim) and
/// the boundary model (volume, restFluidPart, gain, hydrostaticOffset).
/// With delta-SPH the densities are the state the GPU continues from (at step 0 the core's hydrostatic
/// start density); with summation density they are recomputed.
export class GpuSimulation {
  constructor(device, setup, arrays) {
    this.device = device;
    this.dim = setup.dimension;
    this.n = setup.count;
    this.nb = setup.boundaryCount;
    this.time = setup.time;
    this.step = setup.step;
    this.lastDt = 0;
    this.failure = null;
    this.iterations = null;  // PBF, DFSPH: the last batch's iteration counts
    const dim = this.dim, n = this.n;
    // The grid covers the domain, the wall layers and a margin of one support radius, cells H wide.
    const H = setup.supportRadius;
    const margin = 2 * setup.positionSlack + H;
    const lo = [0, 0, 0], dims = [1, 1, 1];
    for (let a = 0; a < dim; ++a) {
      lo[a] = setup.domain.min[a] - margin;
      dims[a] = Math.max(1, Math.ceil((setup.domain.max[a] + margin - lo[a]) / H));
    }
    this.cells = dims[0] * dims[1] * dims[2];
    this.gridLo = lo;
    this.gridDims = dims;
    this.paramData = new ArrayBuffer(P.size * 4);
    this.f32 = new Float32Array(this.paramData);
    this.u32 = new Uint32Array(this.paramData);
    const usage = GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC | GPUBufferUsage.COPY_DST;
    const buf = (bytes, label, u = usage) => device.createBuffer({ size: Math.max(16, Math.ceil(bytes / 16) * 16), usage: u, label });
    const groups = Math.ceil(n / WG);
    const b = (this.b = {
      params: buf(P.size * 4, 'params', GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST),
      pos: buf(n * 16, 'pos'), vel: buf(n * 16, 'vel'), posSorted: buf(n * 16, 'posSorted'), velSorted: buf(n * 16, 'velSorted'),
      acc: buf(n * 16, 'acc'), rate: buf(n * 4, 'rate'), rhoP: buf(n * 8, 'rhoP'), count: buf(n * 4, 'count'), keys: buf(n * 8, 'keys'),
      cellCount: buf(this.cells * 4, 'cellCount'), cellStart: buf((this.cells + 1) * 8, 'cellStart'),
      blockSums: buf(Math.ceil(this.cells / 256) * 4, 'blockSums'),
      bpos: buf(Math.max(this.nb, 1) * 16, 'bpos'), bmodel: buf(Math.max(this.nb, 1) * 16, 'bmodel'), bterm: buf(Math.max(this.nb, 1) * 4, 'bterm'),
      partials: buf(groups * 16, 'partials'), statPartials: buf(groups * 32, 'statPartials'),
      state: buf(STATE_BYTES, 'state'), stats: buf(STATS_BYTES, 'stats'), dtLog: buf(LOG_BYTES, 'dtLog'),
      packed: buf(n * (dim + 1) * 4, 'packed'), xsphDv: buf(n * 16, 'xsphDv'),
    });
    this.frameBytes = STATE_BYTES + STATS_BYTES + LOG_BYTES + SOLVE_BYTES + n * (dim + 1) * 4;
    this.staging = device.createBuffer({ size: this.frameBytes, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST, label: 'staging' });
    this.grid = new GridSort(device, dim, b, n, this.cells);
    this.statsPasses = new StatsPasses(device, dim, b, n);
    this.wcsph = null;
    this.pbf = null;
    this.dfsph = null;
    this.setConstants(setup);
    this.upload(arrays);
    // The initial state's densities (and WCSPH's pressures, DFSPH's warm start), as the core has them.
    device.queue.writeBuffer(b.params, 0, this.paramData);
    const enc = device.createCommandEncoder();
    if (this.dfsph) this.dfsph.start(enc, this.grid, arrays.startPressures);
    else {
      this.grid.encode(enc);
      if (this.pbf) encodeDispatches(enc, this.pbf.densityOnly, 'count');
      else this.wcsph.encode(enc, false, null, this.wcsph.densityOnly);
    }
    device.queue.submit([enc.finish()]);
  }

  /// The solver's passes for `name` ('wcsph', 'pbf' or 'dfsph'), made at the first use and kept across
  /// runtime switches; this.pbf and this.dfsph are null while another solver steps. A switch to DFSPH starts
  /// its warm starts and step limit afresh, as the core's new solver does.
  useSolver(name) {
    this.pbf = null;
    const was = this.dfsph;
    this.dfsph = null;
    if (name === 'pbf') {
      this.pbfPasses ||= new PbfPasses(this.device, this.dim, this.b, this.n, this.nb);
      this.pbf = this.pbfPasses;
    } else if (name === 'dfsph') {
      this.dfsphPasses ||= new DfsphPasses(this.device, this.dim, this.b, this.n, this.nb);
      if (!was) this.dfsphPasses.reset();
      this.dfsph = this.dfsphPasses;
    } else {
      this.wcsph ||= new WcsphPasses(this.device, this.dim, this.b, this.n, this.nb, this.cells);
    }
  }

  /// Writes the constants of `setup` (gpuSetupJson()) into the parameter block; the particles stay.
  setConstants(setup) {
    const f = this.f32, u = this.u32, dim = this.dim;
    f.set([...this.gridLo, 1 / setup.supportRadius], P.gridMin);
    u.set([...this.gridDims, this.cells], P.gridDims);
    const g = [0, 0, 0];
    for (let a = 0; a < dim; ++a) g[a] = setup.gravity[a];
    f.set([...g, setup.mass], P.gravity);
    const lower = [-1e30, -1e30, -1e30], upper = [1e30, 1e30, 1e30];
    for (let a = 0; a < dim; ++a) {
      lower[a] = setup.domain.min[a] - setup.positionSlack;
      upper[a] = setup.domain.max[a] + setup.positionSlack;
    }
    f.set([...lower, setup.supportRadius], P.lower);
    f.set([...upper, setup.smoothingLength], P.upper);
    u.set([this.n, this.nb, setup.kernel === 'wendland_c2' ? 1 : 0, setup.eos.name === 'linear' ? 1 : 0], P.counts);
    f.set([setup.restDensity, setup.eos.speedOfSound, setup.eos.gamma, setup.eos.clampNegative ? 1 : 0], P.eos);
    f[P.visc] = setup.viscosity.alpha;
    f[P.visc + 1] = setup.viscosity.boundaryAlpha;
    f[P.visc + 2] = setup.kernelSigma;
    f.set([setup.solver.cfl, setup.solver.dtMin, setup.solver.dtMax, setup.solver.blowupDensityError], P.step);
    f[P.density] = setup.densityDiffusion;
    u[P.misc + 3] = VISCOSITY[setup.viscosity.model];
    f[P.density + 2] = setup.viscosity.kinematic;
    f[P.density + 3] = setup.surfaceTension;
    if (setup.surfaceTension > 0) this.surfacePasses ||= new SurfaceTensionPasses(this.device, dim, this.b, this.n);
    // XSPH's drift for WCSPH and DFSPH (PBF smooths in its own step, from the same coefficient).
    f[P.pbf + 3] = setup.viscosity.xsph;
    const xsph = setup.viscosity.xsph > 0 && setup.solver.name !== 'pbf';
    if (xsph) this.xsphPass ||= new XsphPass(this.device, dim, this.b, this.n);
    // The passes that follow the solver's density pass.
    const after = [setup.surfaceTension > 0 ? this.surfacePasses : null, xsph ? this.xsphPass : null].filter(Boolean);
    this.afterDensity = after.length ? { encode: (enc) => after.forEach((p) => p.encode(enc)) } : null;
    this.useSolver(setup.solver.name);
    if (this.pbf) this.pbf.setConstants(setup, f, u, P);
    if (this.dfsph) this.dfsph.setConstants(setup, f, u, P);
    this.setup = setup;
    this.paramsDirty = true;
  }

  /// Replaces the boundary model (volumes, rest parts, gains, offsets), e.g. after a runtime change of c0.
  setBoundary(arrays) {
    const nb = this.nb, dim = this.dim;
    if (!nb) return;
    // The walls sorted into the grid's cells once (they do not move): cellStart's second half.
    const cellOf = new Uint32Array(nb), counts = new Uint32Array(this.cells + 1);
    const inv = 1 / this.setup.supportRadius;
    for (let k = 0; k < nb; ++k) {
      let c = 0, stride = 1;
      for (let a = 0; a < 3; ++a) {
        const x = a < dim ? arrays.boundary[k * dim + a] : 0;
        const i = Math.min(this.gridDims[a] - 1, Math.max(0, Math.floor((x - this.gridLo[a]) * inv)));
        c += i * stride;
        stride *= this.gridDims[a];
      }
      cellOf[k] = c;
      counts[c + 1] += 1;
    }
    for (let c = 0; c < this.cells; ++c) counts[c + 1] += counts[c];
    const fill = counts.slice();
    const bpos = new Float32Array(nb * 4), bmodel = new Float32Array(nb * 4);
    for (let k = 0; k < nb; ++k) {
      const s = fill[cellOf[k]]++;
      for (let a = 0; a < dim; ++a) bpos[s * 4 + a] = arrays.boundary[k * dim + a];
      bpos[s * 4 + 3] = arrays.volume[k];
      bmodel[s * 4] = arrays.restFluidPart[k];
      bmodel[s * 4 + 1] = arrays.gain[k];
      bmodel[s * 4 + 2] = arrays.hydrostaticOffset[k];
    }
    const q = this.device.queue;
    q.writeBuffer(this.b.bpos, 0, bpos);
    q.writeBuffer(this.b.bmodel, 0, bmodel);
    q.writeBuffer(this.b.cellStart, (this.cells + 1) * 4, counts);
  }

  upload(arrays) {
    const n = this.n, dim = this.dim;
    const pos = new Float32Array(n * 4), vel = new Float32Array(n * 4);
    const ids = new Uint32Array(pos.buffer);
    for (let i = 0; i < n; ++i) {
      for (let a = 0; a < dim; ++a) {
        pos[i * 4 + a] = arrays.positions[i * dim + a];
        vel[i * 4 + a] = arrays.velocities[i * dim + a];
      }
      vel[i * 4 + 3] = arrays.densities[i];  // the density travels with the velocity, in its w
      ids[i * 4 + 3] = arrays.ids[i];  // the id travels with the position, in its w
    }
    const q = this.device.queue;
    q.writeBuffer(this.b.pos, 0, pos);
    q.writeBuffer(this.b.vel, 0, vel);
    q.writeBuffer(this.b.state, 0, new Uint32Array(8));
    this.setBoundary(arrays);
  }

  /// Sets the pointer force (rivulet::PointerForce values; active false removes it).
  setPointer(active, c, v, radius, strength, drag) {
    const f = this.f32;
    f.set([c[0], c[1], this.dim === 3 ? c[2] : 0, active ? radius : 0], P.pointer);
    f.set([v[0], v[1], this.dim === 3 ? v[2] : 0, strength], P.pointerVel);
    f[P.visc + 3] = drag;
    this.paramsDirty = true;
  }

  /// Takes up to `steps` steps (at most MAX_BATCH; none once failed), computes the stats and the field
  /// `field` (a rivulet::Field number; the GPU's fields: GPU_FIELDS, others pack the pressure) and reads
  /// them back. Resolves to {steps, time, step, dt, stats, packed (positions then field, a copy), failure,
  /// iterations (PBF and DFSPH: {most, short, mean, encoded} of the last batch that took steps, DFSPH's for
  /// its density solve with its divergence solve's in `divergence`; else null)}.
  async run(steps, field) {
    const device = this.device, b = this.b, n = this.n;
    const k = this.failure ? 0 : Math.max(0, Math.min(MAX_BATCH, steps | 0));
    this.u32[P.misc] = GPU_FIELDS.has(field) ? field : 1;
    device.queue.writeBuffer(b.params, 0, this.paramData);
    this.paramsDirty = false;
    device.queue.writeBuffer(b.state, 4, new Uint32Array([0]));  // steps of this batch
    const pbf = this.pbf, dfsph = this.dfsph;
    if (pbf) device.queue.writeBuffer(pbf.own.solve, 0, new Uint32Array(SOLVE_BYTES / 4));
    if (dfsph) dfsph.resetBatch();
    const enc = device.createCommandEncoder();
    for (let s = 0; s < k; ++s) {
      if (pbf) pbf.encode(enc, this.grid, this.afterDensity);
      else if (dfsph) dfsph.encode(enc, this.grid, this.afterDensity);
      else {
        this.grid.encode(enc);
        this.wcsph.encode(enc, this.f32[P.density] > 0, this.afterDensity);
      }
    }
    this.statsPasses.encode(enc);
    let o = 0;
    enc.copyBufferToBuffer(b.state, 0, this.staging, o, STATE_BYTES); o += STATE_BYTES;
    enc.copyBufferToBuffer(b.stats, 0, this.staging, o, STATS_BYTES); o += STATS_BYTES;
    enc.copyBufferToBuffer(b.dtLog, 0, this.staging, o, LOG_BYTES); o += LOG_BYTES;
    if (pbf) enc.copyBufferToBuffer(pbf.own.solve, 0, this.staging, o, SOLVE_BYTES);
    if (dfsph) enc.copyBufferToBuffer(dfsph.own.solve, DFSPH_BATCH_OFFSET, this.staging, o, DFSPH_SOLVE_BYTES - DFSPH_BATCH_OFFSET);
    o += SOLVE_BYTES;
    enc.copyBufferToBuffer(b.packed, 0, this.staging, o, n * (this.dim + 1) * 4);
    device.queue.submit([enc.finish()]);
    await this.staging.mapAsync(GPUMapMode.READ);
    const bytes = this.staging.getMappedRange();
    const state = new Uint32Array(bytes, 0, 8), statef = new Float32Array(bytes, 0, 8);
    const stats = new Float32Array(bytes, STATE_BYTES, 8);
    // A particle left the domain in the batch's last step, undone on the GPU: the step does not count.
    if (!state[0] && state[2]) {
      state[0] = FAILURE.escaped;
      state[1] -= 1;
    }
    const taken = Math.min(state[1], k);
    const log = new Float32Array(bytes, STATE_BYTES + STATS_BYTES, MAX_BATCH);
    for (let s = 0; s < taken; ++s) this.time += log[s];
    if (taken > 0) this.lastDt = log[taken - 1];
    this.step += taken;
    if (state[0] && !this.failure) this.failure = this.message(state[0], statef);
    // PBF: the batch's most iterations in a step, steps that needed more than were encoded, their mean.
    if (pbf && taken > 0) {
      const solve = new Uint32Array(bytes, STATE_BYTES + STATS_BYTES + LOG_BYTES, SOLVE_BYTES / 4);
      this.iterations = { most: solve[2], short: solve[3], mean: solve[5] ? solve[4] / solve[5] : 0, encoded: pbf.iterations };
      pbf.adapt(solve);
    }
    if (dfsph && taken > 0) {
      this.iterations = dfsph.adapt(new Uint32Array(bytes, STATE_BYTES + STATS_BYTES + LOG_BYTES, SOLVE_BYTES / 4).slice());
    }
    const iterations = pbf || dfsph ? this.iterations : null;
    const packed = new Float32Array(bytes, STATE_BYTES + STATS_BYTES + LOG_BYTES + SOLVE_BYTES, n * (this.dim + 1)).slice();
    const result = {
      steps: taken, time: this.time, step: this.step, dt: this.lastDt, packed, failure: this.failure, iterations,
      stats: { kineticEnergy: stats[0], potentialEnergy: stats[1], densityErrorAvg: stats[2], densityErrorMax: stats[3], maxSpeed: stats[4] },
    };
    this.staging.unmap();
    return result;
  }

  // The core's blow-up messages (solvers/pressure_solver.cpp), with the simulated time and step.
  message(code, s) {
    const g = (x) => formatG(x, 3);
    const head = `blew up at t = ${formatG(this.time, 6)} s (step ${this.step}): `;
    const sv = this.setup.solver;
    if (code === FAILURE.density) return `${head}density error ${g(s[7])} exceeds solver.blowup_density_error = ${g(sv.blowupDensityError)}`;
    if (code === FAILURE.acceleration) return `${head}a non-finite acceleration`;
    if (code === FAILURE.dt) {
      return `${head}time step ${g(s[4])} s fell below solver.dt_min = ${g(sv.dtMin)} s (max speed ${g(s[5])} m/s, max acceleration ${g(s[6])} m/s^2)`;
    }
    return `${head}a particle left the domain`;
  }

  /// The particles as the core exports them: {dimension, count, time, positions, velocities, densities,
  /// pressures, ids} (typed arrays in the GPU's present order).
  async particles() {
    const device = this.device, b = this.b, n = this.n, dim = this.dim;
    const read = device.createBuffer({ size: n * 40 + 16, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
    const enc = device.createCommandEncoder();
    enc.copyBufferToBuffer(b.pos, 0, read, 0, n * 16);
    enc.copyBufferToBuffer(b.vel, 0, read, n * 16, n * 16);
    enc.copyBufferToBuffer(b.rhoP, 0, read, n * 32, n * 8);
    device.queue.submit([enc.finish()]);
    await read.mapAsync(GPUMapMode.READ);
    const bytes = read.getMappedRange();
    const p4 = new Float32Array(bytes, 0, n * 4), u4 = new Uint32Array(bytes, 0, n * 4);
    const v4 = new Float32Array(bytes, n * 16, n * 4), rp = new Float32Array(bytes, n * 32, n * 2);
    const out = {
      dimension: dim, count: n, time: this.time, positions: new Float32Array(n * dim), velocities: new Float32Array(n * dim),
      densities: new Float32Array(n), pressures: new Float32Array(n), ids: new Uint32Array(n),
    };
    for (let i = 0; i < n; ++i) {
      for (let a = 0; a < dim; ++a) {
        out.positions[i * dim + a] = p4[i * 4 + a];
        out.velocities[i * dim + a] = v4[i * 4 + a];
      }
      out.ids[i] = u4[i * 4 + 3];
      out.densities[i] = rp[2 * i];
      out.pressures[i] = rp[2 * i + 1];
    }
    read.unmap();
    read.destroy();
    return out;
  }

  /// Frees the GPU buffers.
  destroy() {
    for (const x of Object.values(this.b)) x.destroy();
    this.pbfPasses?.destroy();
    this.dfsphPasses?.destroy();
    this.surfacePasses?.destroy();
    this.staging.destroy();
  }
}

/// x as C's printf("%.<digits>g") writes it (the core's messages): `digits` significant digits, trailing zeros
/// dropped, an exponent of at least two digits when one is used.
export function formatG(x, digits) {
  const v = Number(x);
  if (!Number.isFinite(v)) return String(v).toLowerCase().replace('infinity', 'inf');
  if (v === 0) return '0';
  const exponent = Math.floor(Math.log10(Math.abs(Number(v.toPrecision(digits)))));
  if (exponent < -4 || exponent >= digits) {
    const [m, e] = v.toExponential(digits - 1).split('e');
    const mantissa = m.includes('.') ? m.replace(/0+$/, '').replace(/\.$/, '') : m;
    const sign = e[0] === '-' ? '-' : '+';
    return `${mantissa}e${sign}${e.replace(/^[+-]/, '').padStart(2, '0')}`;
  }
  const fixed = v.toFixed(Math.max(0, digits - 1 - exponent));
  return fixed.includes('.') ? fixed.replace(/0+$/, '').replace(/\.$/, '') : fixed;
}
