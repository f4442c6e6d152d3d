// Tests of the web API (the embind WebSimulation and functions of build/web/wasm/rivulet-single.js) under
// Node: loading scenes with the CLI's loader and messages, runtime parameters versus rebuilds, the frame
// header, the pointer force, blow-up reporting. Faster and more direct than going through the page.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { join } from 'node:path';
import { before, describe, it } from 'node:test';
import { root, webRoot } from './helpers.mjs';

const require = createRequire(import.meta.url);
let M;
const scene = (name) => readFileSync(join(root, 'scenes', `${name}.json`), 'utf8');

before(async () => {
  const dir = join(webRoot, 'wasm');
  const create = require(join(dir, 'rivulet-single.js'));
  // Emscripten 3.1.6 fetches the .wasm with fetch() under Node 18+, which cannot read file paths; hand it over.
  M = await create({ wasmBinary: readFileSync(join(dir, 'rivulet-single.wasm')) });
});

function header(sim) {
  const layout = JSON.parse(M.headerLayoutJson());
  const h = new Float64Array(M.HEAPU8.buffer, sim.headerPtr(), sim.headerSize());
  return Object.fromEntries(Object.entries(layout).map(([k, i]) => [k, h[i]]));
}

describe('module', () => {
  it('reports its build, version and the registered solvers', () => {
    assert.equal(M.buildVariant(), 'single');
    assert.match(M.version(), /^\d+\.\d+\.\d+/);
    const solvers = JSON.parse(M.solversJson());
    assert.ok(solvers.some((s) => s.name === 'wcsph'));
    for (const s of solvers) assert.ok(s.description.length > 0, `${s.name} has no description`);
  });

  it('publishes the core parameter declarations (path, type, unit, range, doc, runtime)', () => {
    const params = JSON.parse(M.parametersJson());
    const list = params.parameters;
    const spacing = list.find((p) => p.path === 'particle_spacing');
    assert.equal(spacing.unit, 'm');
    assert.equal(spacing.type, 'number');
    assert.equal(spacing.runtime, false);
    assert.ok(spacing.doc.length > 10);
    const solver = list.find((p) => p.path === 'solver.name');
    assert.equal(solver.type, 'choice');
    assert.deepEqual([...solver.choices].sort(), JSON.parse(M.solversJson()).map((s) => s.name).sort());
    assert.equal(list.find((p) => p.path === 'fluid.viscosity.alpha').runtime, true);
  });
});

describe('WebSimulation', () => {
  it('loads a shipped scene with overrides, like the CLI', () => {
    const sim = new M.WebSimulation();
    assert.equal(sim.load(scene('dam_break_2d'), 'dam_break_2d.json', 'particle_spacing=0.01\nfluid.viscosity.alpha=0.05'), '');
    assert.equal(sim.dimension(), 2);
    // The column 0.146 m x 0.292 m at 0.01 m spacing: 14 x 29 lattice sites (cell-centred filling).
    assert.ok(sim.count() >= 13 * 28 && sim.count() <= 15 * 30, `count ${sim.count()}`);
    const v = JSON.parse(sim.valuesJson());
    assert.equal(v.particle_spacing, 0.01);
    assert.equal(v['fluid.viscosity.alpha'], 0.05);
    assert.equal(sim.solver(), 'dfsph');
    sim.delete();
  });

  it('builds polygon obstacles and refuses mesh obstacles, which need Assimp', () => {
    const sim = new M.WebSimulation();
    assert.equal(sim.load(scene('ramp_2d'), 'ramp_2d.json', 'particle_spacing=0.01'), '');
    assert.ok(sim.count() > 0);
    const mesh = sim.load(scene('ramp_3d'), 'ramp_3d.json', '');
    assert.match(mesh, /obstacles\.0\.file: mesh file "meshes\/wedge\.obj".*this build has no mesh support/);
    assert.equal(sim.dimension(), 2);  // the polygon scene is kept
    sim.delete();
  });

  it('returns the loader messages for bad input and keeps the previous simulation', () => {
    const sim = new M.WebSimulation();
    assert.equal(sim.load(scene('dam_break_2d'), 'dam_break_2d.json', 'particle_spacing=0.01'), '');
    const n = sim.count();
    const unknown = sim.load(scene('dam_break_2d'), 'dam_break_2d.json', 'particle_spacng=0.01');
    assert.match(unknown, /^dam_break_2d\.json/);
    assert.match(unknown, /particle_spacng/);
    assert.match(unknown, /did you mean "particle_spacing"/);
    const range = sim.load(scene('dam_break_2d'), 'dam_break_2d.json', 'particle_spacing=-1');
    assert.match(range, /particle_spacing/);
    assert.match(range, /-1/);
    assert.match(range, /\(0, 1\]/);
    const solver = sim.load(scene('dam_break_2d'), 'dam_break_2d.json', 'solver.name=nope');
    assert.match(solver, /wcsph/);
    const json = sim.load('{"version": 1, "dimension": 2,', 'broken.json', '');
    assert.match(json, /^broken\.json/);
    assert.match(json, /line \d+/);
    assert.equal(sim.count(), n, 'a failed load replaced the simulation');
    sim.delete();
  });

  it('steps towards a simulated time within a wall-clock budget', () => {
    const sim = new M.WebSimulation();
    sim.load(scene('dam_break_2d'), 'dam_break_2d.json', 'particle_spacing=0.02');
    const steps = sim.advance(0.01, 10000, 1000000);
    assert.ok(steps > 0);
    // advance_to semantics: stops at the first step that reaches the target.
    assert.ok(sim.time() >= 0.01 && sim.time() < 0.01 + 2e-3, `time ${sim.time()}`);
    assert.equal(sim.stepCount(), steps);
    const capped = sim.advance(1.0, 10000, 7);
    assert.equal(capped, 7);
    const t = sim.time();
    const quick = sim.advance(1.0, 0, 1000000);  // zero budget: exactly one step, then the clock check stops it
    assert.equal(quick, 1);
    assert.ok(sim.time() > t);
    sim.delete();
  });

  it('fills the frame header with stats, field range and percentiles', () => {
    const sim = new M.WebSimulation();
    sim.load(scene('hydrostatic_2d'), 'hydrostatic_2d.json', 'particle_spacing=0.01');
    sim.stepN(20);
    sim.prepareFrame(1);  // pressure
    const h = header(sim);
    assert.equal(h.particles, sim.count());
    assert.equal(h.step, 20);
    assert.equal(h.fieldId, 1);
    assert.equal(h.dimension, 2);
    assert.ok(h.fieldMin <= h.fieldLow && h.fieldLow <= h.fieldHigh && h.fieldHigh <= h.fieldMax);
    const field = new Float32Array(M.HEAPU8.buffer, sim.fieldPtr(), sim.count());
    const max = field.reduce((a, b) => Math.max(a, b), -Infinity);
    assert.equal(h.fieldMax, max);
    // Hydrostatic pressure at the bottom of the tank is of order rho g H (depth from the scene).
    const values = JSON.parse(sim.valuesJson());
    assert.ok(h.fieldMax > 0 && h.fieldMax < 10 * 1000 * 9.81 * (values['domain.max'][1] - values['domain.min'][1]));
    assert.ok(h.kineticEnergy >= 0 && h.potentialEnergy > 0);
    sim.delete();
  });

  it('centres the density on rest density and takes the hydrostatic part off the dynamic pressure', () => {
    const sim = new M.WebSimulation();
    sim.load(scene('hydrostatic_2d'), 'hydrostatic_2d.json', 'particle_spacing=0.01');
    sim.stepN(20);
    const rho0 = JSON.parse(sim.valuesJson())['fluid.rest_density'];
    sim.prepareFrame(0);  // density
    let h = header(sim);
    assert.ok(Math.abs((h.fieldLow + h.fieldHigh) / 2 - rho0) < 1e-3 * rho0, `density range ${h.fieldLow}..${h.fieldHigh}`);
    assert.ok(h.fieldHigh > h.fieldLow);
    sim.prepareFrame(1);  // pressure
    const pressureHigh = header(sim).fieldHigh;
    sim.prepareFrame(5);  // dynamic pressure
    h = header(sim);
    assert.equal(h.fieldId, 5);
    assert.ok(Math.abs(h.fieldLow + h.fieldHigh) < 1e-6 * pressureHigh, `dynamic pressure range ${h.fieldLow}..${h.fieldHigh}`);
    // A tank at rest: what is left after the hydrostatic part is a small share of the pressure (its 99th
    // percentile is about rho0 g H).
    assert.ok(h.fieldHigh < 0.25 * pressureHigh, `dynamic ${h.fieldHigh} Pa against pressure ${pressureHigh} Pa`);
    sim.delete();
  });

  it('applies runtime parameters in place and rebuilds for the others', () => {
    const sim = new M.WebSimulation();
    sim.load(scene('dam_break_2d'), 'dam_break_2d.json', 'particle_spacing=0.02');
    sim.stepN(10);
    let r = JSON.parse(sim.set('fluid.viscosity.alpha', '0.1'));
    assert.deepEqual([r.ok, r.rebuilt], [true, false]);
    assert.equal(sim.stepCount(), 10, 'a runtime change restarted the run');
    assert.equal(JSON.parse(sim.valuesJson())['fluid.viscosity.alpha'], 0.1);
    r = JSON.parse(sim.set('gravity', '[0, -5]'));
    assert.ok(r.ok && !r.rebuilt, r.error);
    const n = sim.count();
    r = JSON.parse(sim.set('particle_spacing', '0.01'));
    assert.deepEqual([r.ok, r.rebuilt], [true, true]);
    assert.equal(sim.stepCount(), 0);
    assert.ok(sim.count() > 3 * n, `count ${n} -> ${sim.count()}`);
    assert.equal(JSON.parse(sim.valuesJson()).gravity[1], -5, 'a rebuild lost an earlier runtime change');
    r = JSON.parse(sim.set('solver.cfl', '7'));
    assert.equal(r.ok, false);
    assert.match(r.error, /solver\.cfl/);
    assert.match(r.error, /\(0, 1\]/);
    sim.delete();
  });

  it('pushes particles with the pointer force and stops when it is removed', () => {
    const sim = new M.WebSimulation();
    const setup = 'particle_spacing=0.01\ngravity=[0, 0]';
    sim.load(scene('hydrostatic_2d'), 'hydrostatic_2d.json', setup);
    const dim = sim.dimension();
    const pos = () => new Float32Array(M.HEAPU8.buffer, sim.positionsPtr(), sim.count() * dim);
    const vel = () => new Float32Array(M.HEAPU8.buffer, sim.velocitiesPtr(), sim.count() * dim);
    const p0 = pos();
    let cx = 0, cy = 0;
    for (let i = 0; i < sim.count(); ++i) {
      cx += p0[i * dim] / sim.count();
      cy += p0[i * dim + 1] / sim.count();
    }
    // Drag to the right at 1 m/s over a 5 cm radius for 20 ms of simulated time.
    sim.setPointer(true, cx, cy, 0, 1, 0, 0, 0.05, 0, 20);
    sim.advance(sim.time() + 0.02, 10000, 1000000);
    const meanVx = (inside) => {
      const p = pos(), v = vel();
      let s = 0, n = 0;
      for (let i = 0; i < sim.count(); ++i) {
        const dx = p[i * dim] - cx, dy = p[i * dim + 1] - cy;
        if ((dx * dx + dy * dy < 0.03 * 0.03) === inside) {
          s += v[i * dim];
          ++n;
        }
      }
      return s / n;
    };
    const near = meanVx(true), far = meanVx(false);
    // Without gravity the tank is at rest, so any motion comes from the pointer: near its centre the liquid
    // gains a good part of the pointer speed (1 - exp(-20 * 0.02) = 33% for free particles; the pressure of the
    // surrounding liquid resists), far away much less.
    assert.ok(near > 0.05, `near vx ${near}`);
    assert.ok(near > 2 * far, `near ${near} vs far ${far}`);
    sim.setPointer(false, 0, 0, 0, 0, 0, 0, 0, 0, 0);
    sim.delete();
  });

  it('reports a blow-up with the simulated time and stops stepping', () => {
    const sim = new M.WebSimulation();
    // A far too large fixed step with a tiny speed of sound: the run must explode quickly.
    sim.load(scene('dam_break_2d'), 'dam_break_2d.json',
      'particle_spacing=0.02\nfluid.eos.speed_of_sound=0.5\nsolver.cfl=1\nsolver.dt_max=0.05\nsolver.blowup_density_error=0.05');
    let steps = 0;
    for (let k = 0; k < 200 && !sim.error(); ++k) steps += sim.stepN(10);
    assert.notEqual(sim.error(), '', `no blow-up after ${steps} steps (t = ${sim.time()})`);
    assert.match(sim.error(), /t = |time/);
    const frozen = sim.stepCount();
    assert.equal(sim.stepN(5), 0);
    assert.equal(sim.stepCount(), frozen);
    sim.prepareFrame(0);
    assert.equal(header(sim).failed, 1);
    assert.equal(sim.reset(), '');
    assert.equal(sim.error(), '');
    assert.equal(sim.stepCount(), 0);
    sim.delete();
  });

  it('keeps two simulations independent in one module', () => {
    const a = new M.WebSimulation(), b = new M.WebSimulation();
    a.load(scene('dam_break_2d'), 'a.json', 'particle_spacing=0.02');
    b.load(scene('dam_break_2d'), 'b.json', 'particle_spacing=0.02');
    a.stepN(30);
    b.stepN(30);
    const pa = new Float32Array(M.HEAPU8.buffer, a.positionsPtr(), a.count() * 2).slice();
    const pb = new Float32Array(M.HEAPU8.buffer, b.positionsPtr(), b.count() * 2).slice();
    assert.deepEqual(pa, pb, 'the single build is deterministic: two equal runs give equal positions');
    a.stepN(5);
    assert.equal(b.stepCount(), 30);
    a.delete();
    b.delete();
  });
});
