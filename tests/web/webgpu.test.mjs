// The WebGPU backend on Chromium's software adapter (SwiftShader; docs/web.md, WebGPU): the same steps as
// the core at a pinned dt (WCSPH with summation density and delta-SPH, DFSPH), a dam break to t = 0.5 s, PBF
// and DFSPH (a tank at rest, the dam break against Martin & Moyce and against the core), and the page's choice
// of backend (WebGPU where an adapter exists and the options allow, WebAssembly with a notice otherwise). SwiftShader runs compute on
// the CPU at a few milliseconds per dispatch, so the scenes are a few hundred particles.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { after, before, describe, it } from 'node:test';
import { canvasPixels, coveredFraction, differingFraction, frames, launch, openPage, record, root, shot, startServer, waitSteps, webgpuArgs } from './helpers.mjs';

let server, browser;
before(async () => {
  server = await startServer(true);
  browser = await launch(undefined, webgpuArgs);
});
after(async () => {
  await browser?.close();
  await server?.close();
});

const query = (o) => Object.entries(o).map(([k, v]) => `${k}=${encodeURIComponent(v)}`).join('&');

/// Opens `scene` with `overrides` on `backend`, resets paused, takes exactly `steps` steps and returns the
/// particles (arrays) and stats.
async function stepped(backend, scene, overrides, steps) {
  const page = await openPage(browser.context, `${server.url}?${query({ scene, ...overrides, backend })}`);
  await page.evaluate(() => window.rivulet.pause());
  await page.evaluate(() => window.rivulet.reset());
  // The stats come with the frames: wait for the reset's before counting steps from it.
  await page.waitForFunction(() => window.rivulet.stats().step === 0, null, { timeout: 30000, polling: 50 });
  await page.evaluate((n) => window.rivulet.step(n), steps);
  await page.waitForFunction((n) => window.rivulet.stats().step >= n, steps, { timeout: 60000, polling: 100 });
  const out = await page.evaluate(async () => {
    const p = await window.rivulet.particles();
    const s = window.rivulet.stats();
    return { s, n: p.count, dim: p.dimension, pos: Array.from(p.positions), rho: Array.from(p.densities), p: Array.from(p.pressures), ids: Array.from(p.ids) };
  });
  assert.deepEqual(page.errors, []);
  await page.close();
  return out;
}

/// Largest differences between two exports, matched by particle id.
function compare(a, b) {
  assert.equal(a.n, b.n, 'particle counts differ');
  const at = new Map(a.ids.map((id, i) => [id, i]));
  let dx = 0, drho = 0, dp = 0, pmax = 0;
  for (let j = 0; j < b.n; ++j) {
    const i = at.get(b.ids[j]);
    for (let d = 0; d < a.dim; ++d) dx = Math.max(dx, Math.abs(a.pos[i * a.dim + d] - b.pos[j * b.dim + d]));
    drho = Math.max(drho, Math.abs(a.rho[i] - b.rho[j]));
    dp = Math.max(dp, Math.abs(a.p[i] - b.p[j]));
    pmax = Math.max(pmax, Math.abs(a.p[i]));
  }
  return { dx, drho, dp, pmax };
}


/// Martin & Moyce (1952), Table 2: [T, Z] with T = t sqrt(2 g / a), Z = front / a (tests/data).
const martinMoyce = readFileSync(join(root, 'tests', 'data', 'martin_moyce_1952_front.csv'), 'utf8').split('\n')
  .filter((l) => /^[0-9]/.test(l)).map((l) => l.split(',').map(Number));

/// Surge front (m), as tests/test_validation_common.h: the largest x among particles with at least two others
/// within `radius` (spray ahead of the front is not the front), plus half a spacing.
function surgeFront(pos, n, radius, spacing) {
  const order = Array.from({ length: n }, (_, i) => i).sort((a, b) => pos[2 * b] - pos[2 * a]);
  for (const i of order) {
    let near = 0;
    for (let j = 0; j < n && near < 2; ++j) {
      if (j !== i && Math.hypot(pos[2 * i] - pos[2 * j], pos[2 * i + 1] - pos[2 * j + 1]) < radius) ++near;
    }
    if (near >= 2) return pos[2 * i] + 0.5 * spacing;
  }
  return 0;
}

/// Linear interpolation of samples [[T, Z]...] (sorted by T), clamped outside them.
function interpolate(s, T) {
  if (T <= s[0][0]) return s[0][1];
  if (T >= s.at(-1)[0]) return s.at(-1)[1];
  const k = s.findIndex(([t]) => t >= T);
  const [t0, z0] = s[k - 1], [t1, z1] = s[k];
  return z0 + (z1 - z0) * (T - t0) / (t1 - t0);
}

/// The 2D dam break (a = 0.146 m) on `solver` at `spacing` on `backend`, sampled every `every` steps to
/// t = 0.28 s (T = 3.25): [{T, Z}] of the surge front, the deepest penetration past a wall plane (m), the
/// mean density errors and the particle count. One run per solver and backend, shared by the tests below.
const damBreaks = new Map();
function damBreak(solver, backend, spacing = 0.0146, every = 8) {
  const key = `${solver} ${backend} ${spacing}`;
  if (!damBreaks.has(key)) damBreaks.set(key, (async () => {
    const a = 0.146, tank = [0.584, 0.4];
    const o = { particle_spacing: spacing, 'solver.name': solver, backend };
    const page = await openPage(browser.context, `${server.url}?${query({ scene: 'dam_break_2d', ...o })}`);
    await page.evaluate(() => window.rivulet.pause());
    await page.evaluate(() => window.rivulet.reset());
    await page.waitForFunction(() => window.rivulet.stats().step === 0, null, { timeout: 30000, polling: 50 });
    const front = [], errors = [];
    let penetration = 0, s, n = 0, mostIterations = 0;
    for (let k = 0; ; k += every) {
      const q = await page.evaluate(async () => {
        const p = await window.rivulet.particles();
        return { s: window.rivulet.stats(), n: p.count, pos: Array.from(p.positions) };
      });
      s = q.s;
      n = q.n;
      assert.equal(s.backend, backend);
      assert.equal(s.failed, null);
      for (let i = 0; i < n; ++i) {
        const x = q.pos[2 * i], y = q.pos[2 * i + 1];
        penetration = Math.max(penetration, -x, -y, x - tank[0], y - tank[1]);
      }
      const T = s.time * Math.sqrt(2 * 9.81 / a);
      front.push([T, surgeFront(q.pos, n, 1.5 * spacing, spacing) / a]);
      if (k > 0) errors.push(s.densityErrorAvg);
      mostIterations = Math.max(mostIterations, s.solverIterations);
      if (s.time >= 0.28) break;
      await page.evaluate((m) => window.rivulet.step(m), every);
      await page.waitForFunction((m) => window.rivulet.stats().step >= m, k + every, { timeout: 120000, polling: 50 });
    }
    assert.deepEqual(page.errors, []);
    await page.close();
    const meanError = errors.reduce((x, y) => x + y, 0) / errors.length;
    return { front, penetration, meanError, n, spacing, mostIterations, steps: s.step };
  })());
  return damBreaks.get(key);
}

/// Worst relative error of the front against Martin & Moyce for 0.8 <= T <= 3 at the best global time
/// shift within +-0.2 (the experiment's release instant; tests/test_solver_cases.h).
function frontError(front) {
  let best = { error: Infinity, shift: 0 };
  for (let k = -40; k <= 40; ++k) {
    const dT = 0.005 * k;
    let worst = 0;
    for (const [T, Z] of martinMoyce) if (T >= 0.8 && T <= 3.0) worst = Math.max(worst, Math.abs(interpolate(front, T + dT) - Z) / Z);
    if (worst < best.error - 1e-12) best = { error: worst, shift: dT };
  }
  return best;
}

describe('WebGPU backend', () => {
  for (const [scene, overrides, steps] of [
    ['dam_break_2d', { particle_spacing: 0.008 }, 50],
    ['dam_break_3d_small', { particle_spacing: 0.0292 }, 30],
  ]) {
    it(`takes the core's WCSPH steps: ${scene}, ${steps} steps of 50 us`, async () => {
      // dt_max below the CFL step (0.4 h / (c0 + v) >= 1e-4 s here): both take exactly 50 us per step.
      const o = { ...overrides, 'solver.name': 'wcsph', 'solver.dt_max': 5e-5 };
      const gpu = await stepped('webgpu', scene, o, steps);
      const cpu = await stepped('wasm', scene, o, steps);
      assert.equal(gpu.s.backend, 'webgpu');
      assert.equal(cpu.s.backend, 'wasm');
      assert.equal(gpu.s.step, cpu.s.step);
      assert.ok(Math.abs(gpu.s.time - cpu.s.time) < 1e-9, `time ${gpu.s.time} vs ${cpu.s.time}`);
      const d = compare(cpu, gpu);
      record(`webgpu_vs_wasm_${scene}`, { steps, ...d });
      // Float32 sums in another order (and the core's r^2 kernel table, within 1e-6 of the spline) differ
      // by ~1e-6 of rho0 per step; near rest that moves particles by far less than 1e-4 of the spacing.
      const spacing = overrides.particle_spacing;
      assert.ok(d.dx < 1e-4 * spacing, `positions differ by ${d.dx} m`);
      assert.ok(d.drho < 1e-4 * 1000, `densities differ by ${d.drho} kg/m^3`);
      // dp/drho = c0^2 = 900 m^2/s^2: the density tolerance in pressure.
      assert.ok(d.dp < 900 * 0.1, `pressures differ by ${d.dp} Pa (largest ${d.pmax} Pa)`);
    });
  }

  it("takes the core's delta-SPH steps: pressure_wave_2d, 40 steps of 20 us", async () => {
    // Continuity density with the hydrostatic delta-SPH term (fluid.density_diffusion = 0.1), from the core's
    // hydrostatic start density; dt_max below the CFL and acceleration steps, so both take 20 us per step.
    const spacing = 0.0125, steps = 40;
    const o = { particle_spacing: spacing, 'solver.dt_max': 2e-5 };
    const gpu = await stepped('webgpu', 'pressure_wave_2d', o, steps);
    const cpu = await stepped('wasm', 'pressure_wave_2d', o, steps);
    assert.equal(gpu.s.backend, 'webgpu');
    assert.equal(gpu.s.notice, '');
    assert.equal(cpu.s.backend, 'wasm');
    assert.equal(gpu.s.step, cpu.s.step);
    assert.ok(Math.abs(gpu.s.time - cpu.s.time) < 1e-9, `time ${gpu.s.time} vs ${cpu.s.time}`);
    const d = compare(cpu, gpu);
    record('webgpu_vs_wasm_pressure_wave_2d', { n: gpu.n, steps, ...d });
    // Float32 sums in another order differ by ~1e-6 of rho0 per step; the continuity density integrates
    // them, so after 40 steps by at most ~4e-5 of rho0 (without the diffusion term the densities differ by
    // ~10 kg/m^3 here); positions move by far less than 1e-4 of the spacing.
    assert.ok(d.dx < 1e-4 * spacing, `positions differ by ${d.dx} m`);
    assert.ok(d.drho < 1e-4 * 1000, `densities differ by ${d.drho} kg/m^3`);
    // dp/drho = c0^2 (rho / rho0)^6 <= 900 * 1.13^6 = 1870 m^2/s^2 up to 13% compression: the density
    // tolerance in pressure.
    assert.ok(d.dp < 1870 * 0.1, `pressures differ by ${d.dp} Pa (largest ${d.pmax} Pa)`);
  });

  it('runs a dam break to t = 0.5 s without blow-up, inside the walls, never gaining energy', async () => {
    const o = { scene: 'dam_break_2d', particle_spacing: 0.02, 'fluid.eos.speed_of_sound': 15, 'solver.name': 'wcsph', backend: 'webgpu' };
    const page = await openPage(browser.context, `${server.url}?${query(o)}`);
    await page.evaluate(() => window.rivulet.pause());
    await page.evaluate(() => window.rivulet.reset());
    await page.evaluate(() => window.rivulet.set('run.stepsPerFrame', 100));
    await page.evaluate(() => window.rivulet.resume());
    const energies = [];
    let s;
    for (;;) {
      s = await page.evaluate(() => window.rivulet.stats());
      assert.equal(s.backend, 'webgpu');
      assert.equal(s.failed, null);
      energies.push([s.time, s.kineticEnergy + s.potentialEnergy]);
      if (s.time >= 0.5) break;
      await new Promise((r) => setTimeout(r, 200));
    }
    const p = await page.evaluate(async () => {
      const q = await window.rivulet.particles();
      return { pos: Array.from(q.positions), n: q.count };
    });
    await shot(page, 'webgpu_dam_break_0.5s');
    record('webgpu_dam_break_energy', energies);
    const e0 = energies[0][1];
    // KE + PE can only fall: the artificial viscosity dissipates and compression stores energy; 1e-5 is
    // float32 rounding of the sums over ~100 particles.
    for (const [t, e] of energies) assert.ok(e <= e0 * (1 + 1e-5), `energy ${e} J/m at t = ${t} s above the initial ${e0}`);
    assert.ok(energies.at(-1)[1] < e0, 'the collapse converted no potential energy');
    for (let i = 0; i < p.n; ++i) {
      const x = p.pos[2 * i], y = p.pos[2 * i + 1];
      assert.ok(x >= 0 && x <= 0.584 && y >= 0 && y <= 0.4, `particle ${i} at (${x}, ${y}) is outside the tank`);
    }
    assert.deepEqual(page.errors, []);
    await page.close();
  });

  it("takes the core's DFSPH steps: the 2D and 3D dam breaks, hydrostatic_2d, laminar viscosity, surface tension, XSPH, 40 steps; support ratio 2.75, 10 steps", async () => {
    // dt_max below the CFL step (0.4 h / max(v, sqrt(g H)) >= 1.9 ms for the first 40 ms here): both take
    // exactly 1 ms per step, with both solves, their warm starts and (in the tank) the hydrostatic start; with
    // laminar viscosity nu = 0.01 m^2/s the viscous condition 0.125 h^2 / nu = 0.8 ms sets the step;
    // drop_zero_g_2d has Akinci et al.'s surface tension (gamma = 1) and no gravity; XSPH (eps = 0.5) moves
    // the particles by up to 3e-4 m from where the core's run without it puts them in these 40 steps; at
    // support ratio 2.75 both lower DFSPH's relaxation from 0.7 to 1.98 / 3.20 = 0.62 (solvers/jacobi_bound.h),
    // compared after 10 steps, before the two runs' round-off outgrows the tolerance (docs/web.md, Tests).
    const laminar = { 'fluid.viscosity.model': 'laminar', 'fluid.viscosity.kinematic': 0.01 };
    for (const [scene, spacing, extra = {}, steps = 40] of [['dam_break_2d', 0.008], ['dam_break_3d_small', 0.0292], ['hydrostatic_2d', 0.01],
      ['dam_break_2d', 0.008, laminar], ['drop_zero_g_2d', 0.008], ['dam_break_2d', 0.008, { 'fluid.viscosity.xsph': 0.5 }],
      ['dam_break_2d', 0.008, { 'fluid.kernel.support_ratio': 2.75 }, 10]]) {
      const o = { particle_spacing: spacing, 'solver.name': 'dfsph', 'solver.dt_max': 1e-3, ...extra };
      const gpu = await stepped('webgpu', scene, o, steps);
      const cpu = await stepped('wasm', scene, o, steps);
      assert.equal(gpu.s.backend, 'webgpu');
      assert.equal(gpu.s.notice, '');
      assert.equal(gpu.s.step, cpu.s.step);
      assert.ok(Math.abs(gpu.s.time - cpu.s.time) < 1e-6, `time ${gpu.s.time} vs ${cpu.s.time}`);
      const d = compare(cpu, gpu);
      record(`webgpu_vs_wasm_dfsph_${scene}${Object.keys(extra).map((k) => `_${k.split('.').at(-1)}`).join('')}`, d);
      // Float32 sums in another order; a Jacobi solve that stops on its tolerance one iteration earlier or
      // later moves particles by far less than 1e-3 of the spacing in 40 steps, and the densities by less
      // than the density solve's tolerance (solver.max_density_error = 0.1% of rho0).
      assert.ok(d.dx < 1e-3 * spacing, `${scene}: positions differ by ${d.dx} m`);
      assert.ok(d.drho < 1e-3 * 1000, `${scene}: densities differ by ${d.drho} kg/m^3`);
      // At rest the pressure is the steady part, carried by the warm start: 1% of rho0 g H (H = 0.2 m).
      if (scene === 'hydrostatic_2d') assert.ok(d.dp < 0.01 * 1000 * 9.81 * 0.2, `pressures differ by ${d.dp} Pa (largest ${d.pmax} Pa)`);
    }
  });

  for (const [solver, tolerance, why] of [
    // The 1% operating point of the core's PBF tank test (test_solver_pbf.cpp).
    ['pbf', 0.01, 'the core\'s PBF tank test'],
    // DFSPH's default tolerance, 0.1%.
    ['dfsph', 0.001, 'the default'],
  ]) {
    it(`${solver}: a tank at rest keeps its mean density error within solver.max_density_error`, async () => {
      // The 2D tank at 10 mm (400 particles) at ${why}'s tolerance, 100 steps from the rest lattice.
      const o = { scene: 'hydrostatic_2d', particle_spacing: 0.01, 'solver.name': solver, 'solver.max_density_error': tolerance, backend: 'webgpu' };
      const page = await openPage(browser.context, `${server.url}?${query(o)}`);
      await page.evaluate(() => window.rivulet.pause());
      await page.evaluate(() => window.rivulet.reset());
      await page.waitForFunction(() => window.rivulet.stats().step === 0, null, { timeout: 30000, polling: 50 });
      const samples = [];
      for (let k = 10; k <= 100; k += 10) {
        await page.evaluate(() => window.rivulet.step(10));
        await page.waitForFunction((m) => window.rivulet.stats().step >= m, k, { timeout: 60000, polling: 50 });
        const s = await page.evaluate(() => window.rivulet.stats());
        assert.equal(s.backend, 'webgpu');
        assert.equal(s.notice, '');
        assert.equal(s.failed, null);
        samples.push({ step: s.step, time: s.time, err: s.densityErrorAvg, iterations: s.solverIterations, vmax: s.maxSpeed });
      }
      assert.deepEqual(page.errors, []);
      await page.close();
      record(`webgpu_${solver}_tank`, samples);
      // The solve stops once the mean residual, which bounds the mean compression from above, is within the
      // tolerance; a step cut short by the iteration limit (the core's 100) would show as 100 iterations.
      // From the second batch on: the first one starts from a guessed encoded count before adapting.
      for (const x of samples.slice(1)) {
        assert.ok(x.err <= tolerance, `mean density error ${x.err} at t = ${x.time} s above ${tolerance}`);
        assert.ok(x.iterations < 100, `${x.iterations} iterations at t = ${x.time} s`);
      }
      // At rest: the largest speed a tenth of the free fall from the surface, sqrt(2 g 0.2 m) = 2 m/s, or less
      // (the core's tank settles to ~0.05 m/s).
      assert.ok(samples.at(-1).vmax < 0.1 * Math.sqrt(2 * 9.81 * 0.2), `max speed ${samples.at(-1).vmax} m/s`);
    });

    it(`${solver}: the dam break front follows Martin & Moyce within 10%, no particle through a wall`, async () => {
      const r = await damBreak(solver, 'webgpu');
      const fit = frontError(r.front);
      record(`webgpu_${solver}_dam_break`, { ...r, fit });
      // 10%: the core's criterion (tests/test_solver_cases.h): the experiment's run-to-run scatter and the
      // free-slip floor, with the front resolved to half a spacing, 5% of a at a / 10.
      assert.ok(fit.error <= 0.1, `front off Martin & Moyce by ${(100 * fit.error).toFixed(1)}% (shift ${fit.shift})`);
      // No leak (tests/test_solver_cases.h, expect_no_leak): no particle centre reaches the first wall layer,
      // half a spacing behind the wall plane.
      assert.ok(r.penetration < 0.5 * r.spacing, `a particle ${r.penetration / r.spacing} spacings past a wall plane`);
    });

    it(`${solver}: the dam break on WebGPU agrees with the WebAssembly core`, async () => {
      const gpu = await damBreak(solver, 'webgpu');
      const cpu = await damBreak(solver, 'wasm');
      const T = 2;
      const zg = interpolate(gpu.front, T), zc = interpolate(cpu.front, T);
      record(`webgpu_vs_wasm_${solver}_dam_break`, { T, zg, zc, gpuError: gpu.meanError, cpuError: cpu.meanError, gpuSteps: gpu.steps, cpuSteps: cpu.steps });
      assert.equal(gpu.n, cpu.n);
      // The same solver with float32 sums in another order, and an iteration count that catches up with the
      // batches: the front within 2 spacings, the mean density error within a factor 2.
      assert.ok(Math.abs(zg - zc) * 0.146 < 2 * gpu.spacing, `front at T = ${T}: ${zg} a on WebGPU, ${zc} a on WebAssembly`);
      assert.ok(gpu.meanError < 2 * cpu.meanError && cpu.meanError < 2 * gpu.meanError,
        `mean density error ${gpu.meanError} on WebGPU, ${cpu.meanError} on WebAssembly`);
    });
  }

  it('the page runs on WebGPU, and on WebAssembly when asked', async () => {
    const page = await openPage(browser.context, `${server.url}?scene=dam_break_2d&solver.name=wcsph&particle_spacing=0.01&backend=webgpu`);
    const s = await page.evaluate(() => window.rivulet.stats());
    assert.equal(s.backend, 'webgpu');
    assert.match(s.adapter, /swiftshader/i);
    assert.match(await page.textContent('#backend'), /WebGPU/);
    await frames(page, 4);
    const a = await canvasPixels(page);
    await page.evaluate(() => window.rivulet.set('run.stepsPerFrame', 50));
    await page.waitForFunction((t) => window.rivulet.stats().time > t + 0.05, s.time, { timeout: 60000, polling: 100 });
    await frames(page, 4);
    const b = await canvasPixels(page);
    await shot(page, 'webgpu_dam_break_2d_page');
    assert.ok(differingFraction(a, b) > 0.001, 'the picture did not change');
    // The dynamic pressure of a GPU frame (the core's rule on the read-back pressures): below the pressure
    // at every particle (depth > 0), so its largest value is too; the same paused frame for both views.
    // A frame round trip on SwiftShader takes several animation frames, so the views wait for the range.
    await page.evaluate(() => window.rivulet.pause());
    await page.evaluate(() => window.rivulet.set('view.field', 'pressure'));
    await page.waitForTimeout(2000);
    const p = await page.evaluate(() => window.rivulet.stats());
    await page.evaluate(() => window.rivulet.set('view.field', 'dynamic_pressure'));
    await page.waitForFunction((max) => window.rivulet.stats().fieldMax !== max, p.fieldMax, { timeout: 30000, polling: 100 });
    const d = await page.evaluate(() => window.rivulet.stats());
    assert.equal(d.field, 'dynamic_pressure');
    assert.equal(d.step, p.step);
    assert.ok(d.fieldMax < p.fieldMax, `dynamic pressure max ${d.fieldMax} Pa, pressure max ${p.fieldMax} Pa`);
    await shot(page, 'webgpu_dynamic_pressure');
    await page.evaluate(() => window.rivulet.resume());
    // A solver or option the GPU path does not run yet falls back, with a notice naming it.
    await page.evaluate(() => window.rivulet.set('solver.name', 'iisph'));
    const f = await page.evaluate(() => window.rivulet.stats());
    assert.equal(f.backend, 'wasm');
    assert.match(f.notice, /solver iisph/);
    // delta-SPH (pressure_wave_2d: fluid.density_diffusion = 0.1) runs on the GPU.
    await page.evaluate(() => window.rivulet.load('pressure_wave_2d'));
    const pw = await page.evaluate(() => window.rivulet.stats());
    assert.equal(pw.backend, 'webgpu');
    assert.equal(pw.notice, '');
    await page.waitForFunction(() => window.rivulet.stats().step > 0, null, { timeout: 60000, polling: 100 });
    assert.equal(await page.evaluate(() => window.rivulet.stats().failed), null);
    assert.deepEqual(page.errors, []);
    await page.close();
    const w = await openPage(browser.context, `${server.url}?scene=dam_break_2d&solver.name=wcsph&backend=wasm`);
    assert.equal((await w.evaluate(() => window.rivulet.stats())).backend, 'wasm');
    assert.equal(await w.evaluate(() => window.rivulet.stats().notice), '');
    await w.close();
  });

  it('DFSPH: a blow-up stops the run with the core\'s message and keeps the last good state', async () => {
    // The dam break compresses its floor layers by ~0.5% within the first steps; a blow-up limit of 0.2%
    // must stop it there, as the core does.
    for (const backend of ['webgpu', 'wasm']) {
      const o = { scene: 'dam_break_2d', particle_spacing: 0.008, 'solver.name': 'dfsph', 'solver.blowup_density_error': 0.002, backend };
      const page = await openPage(browser.context, `${server.url}?${query(o)}`);
      await page.waitForFunction(() => window.rivulet.stats().failed, null, { timeout: 60000, polling: 100 });
      const s = await page.evaluate(() => window.rivulet.stats());
      assert.equal(s.backend, backend);
      assert.match(s.failed, /^blew up at t = [0-9.e-]+ s \(step \d+\): density error [0-9.e-]+ exceeds solver\.blowup_density_error = 0\.002$/);
      await frames(page, 4);
      assert.equal((await page.evaluate(() => window.rivulet.stats())).step, s.step, `${backend}: stepped on after the blow-up`);
      const p = await page.evaluate(async () => {
        const q = await window.rivulet.particles();
        return Array.from(q.positions).every(Number.isFinite);
      });
      assert.ok(p, `${backend}: non-finite positions after the blow-up`);
      await page.close();
    }
  });

  it('steps every shipped scene on the GPU and draws it; the 2D and 3D liquid views draw', async () => {
    const page = await openPage(browser.context, `${server.url}?backend=webgpu`);
    const scenes = await page.evaluate(() => window.rivulet.scenes());
    const seen = {};
    for (const { name } of scenes) {
      await page.evaluate((n) => window.rivulet.load(n), name);
      await waitSteps(page, 3, 120000);
      await frames(page, 3);
      const s = await page.evaluate(() => window.rivulet.stats());
      assert.equal(s.scene, name);
      assert.equal(s.backend, 'webgpu', `${name}: ${s.notice}`);
      assert.equal(s.notice, '');
      assert.equal(s.failed, null);
      const px = await canvasPixels(page);
      assert.ok(coveredFraction(px) > 0.01, `${name}: nothing drawn`);
      await shot(page, `webgpu_scene_${name}`);
      seen[name] = { solver: s.solver, particles: s.particles, covered: coveredFraction(px) };
      if (name === 'dam_break_2d' || name === 'dam_break_3d_small') {
        await page.evaluate(() => window.rivulet.set('view.style', 'liquid'));
        await frames(page, 4);
        const liquid = await canvasPixels(page);
        assert.ok(differingFraction(px, liquid) > 0.01, `${name}: particles -> liquid did not change the picture`);
        await shot(page, `webgpu_liquid_${name}`);
        await page.evaluate(() => window.rivulet.set('view.style', 'particles'));
      }
    }
    record('webgpu_scenes', seen);
    assert.deepEqual(page.errors, []);
    await page.close();
  });

  it('falls back to WebAssembly with a notice where WebGPU gives no adapter', async () => {
    const plain = await launch();  // --disable-gpu
    try {
      const page = await openPage(plain.context, `${server.url}?scene=dam_break_2d&solver.name=wcsph`);
      const s = await page.evaluate(() => window.rivulet.stats());
      assert.equal(s.backend, 'wasm');
      assert.match(s.notice, /WebGPU.*WebAssembly/);
      assert.ok(await page.isVisible('#notice'));
      await shot(page, 'webgpu_fallback_notice');
    } finally {
      await plain.close();
    }
  });
});
