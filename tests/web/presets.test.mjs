// The page's scene presets (web/js/presets.js; docs/web.md, GPU-sized presets): which set the adapter picks,
// the particle counts the GPU-sized ones give in the core, the choice on SwiftShader in the page, and the
// WebGPU benchmark (web/tools/bench-web.mjs --backend webgpu) at a tiny size.
import assert from 'node:assert/strict';
import { execFile } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { join } from 'node:path';
import { after, before, describe, it } from 'node:test';
import { promisify } from 'node:util';
import { gpuPresets, presetFor, presetKind, presets } from '../../web/js/presets.js';
import { formatQuery, parseQuery } from '../../web/js/url.js';
import { launch, openPage, root, startServer, webgpuArgs, webRoot } from './helpers.mjs';

const require = createRequire(import.meta.url);

describe('preset choice', () => {
  it('takes the GPU-sized presets on a hardware WebGPU adapter only', () => {
    assert.equal(presetKind({ backend: 'webgpu', adapter: 'nvidia ampere', software: false }), 'gpu');
    assert.equal(presetKind({ backend: 'webgpu', adapter: 'google swiftshader', software: true }), 'small');
    assert.equal(presetKind({ backend: 'webgpu', adapter: '', software: false }), 'small');
    assert.equal(presetKind({ backend: 'wasm', adapter: 'nvidia ampere', software: false }), 'small');
  });

  it('follows the preset URL key and names the valid values for a bad one', () => {
    assert.equal(presetKind({ backend: 'webgpu', adapter: 'google swiftshader', software: true, requested: 'gpu' }), 'gpu');
    assert.equal(presetKind({ backend: 'webgpu', adapter: 'nvidia ampere', software: false, requested: 'small' }), 'small');
    assert.throws(() => presetKind({ backend: 'wasm', requested: 'huge' }), /preset=huge: .*small, gpu/);
    const q = parseQuery('?scene=drop_2d&preset=gpu&backend=webgpu');
    assert.equal(q.preset, 'gpu');
    assert.equal(q.overrides.size, 0);
    assert.equal(formatQuery(q), '?scene=drop_2d&backend=webgpu&preset=gpu');
  });

  it('keeps the small presets for a scene without GPU-sized ones', () => {
    assert.deepEqual(presetFor('drop_zero_g_2d', 'gpu'), presets.drop_zero_g_2d);
    assert.deepEqual(presetFor('dam_break_2d', 'gpu'), gpuPresets.dam_break_2d);
    assert.deepEqual(presetFor('dam_break_2d', 'small'), presets.dam_break_2d);
    assert.deepEqual(presetFor('ramp_2d', 'gpu'), {});
  });

  it('GPU-sized presets give about 40k particles in 2D and 100k in 3D with a solver the GPU runs', async () => {
    const dir = join(webRoot, 'wasm');
    const M = await require(join(dir, 'rivulet-single.js'))({ wasmBinary: readFileSync(join(dir, 'rivulet-single.wasm')) });
    for (const [name, overrides] of Object.entries(gpuPresets)) {
      const sim = new M.WebSimulation();
      const text = readFileSync(join(root, 'scenes', `${name}.json`), 'utf8');
      assert.equal(sim.load(text, `${name}.json`, Object.entries(overrides).map(([k, v]) => `${k}=${v}`).join('\n')), '');
      // The targets of docs/web.md (40k in 2D, 100k in 3D) within the 10% that a round spacing allows.
      const target = sim.dimension() === 2 ? 40000 : 100000;
      assert.ok(Math.abs(sim.count() - target) < 0.1 * target, `${name}: ${sim.count()} particles, target ${target}`);
      assert.match(sim.solver(), /^(wcsph|dfsph)$/, `${name}: solver ${sim.solver()}`);
      sim.delete();
    }
  });
});

describe('presets in the page on SwiftShader', () => {
  let server, browser;
  before(async () => {
    server = await startServer(true);
    browser = await launch(undefined, webgpuArgs);
  });
  after(async () => {
    await browser?.close();
    await server?.close();
  });

  it('a software adapter keeps the small presets', async () => {
    const page = await openPage(browser.context, `${server.url}?backend=webgpu`);
    const s = await page.evaluate(() => window.rivulet.stats());
    assert.equal(s.backend, 'webgpu');
    assert.match(s.adapter, /swiftshader/i);
    assert.equal(s.preset, 'small');
    const v = await page.evaluate(() => window.rivulet.values());
    assert.equal(v.particle_spacing, Number(presets.dam_break_2d.particle_spacing));
    assert.match(page.url(), /particle_spacing=0\.008/);
    assert.doesNotMatch(page.url(), /preset=/);
    assert.deepEqual(page.errors, []);
    await page.close();
  });

  it('preset=gpu opens the GPU-sized preset and stays in the URL; a bad value is reported', async () => {
    const page = await openPage(browser.context, `${server.url}?scene=pressure_wave_2d&backend=wasm&preset=gpu`);
    await page.evaluate(() => window.rivulet.pause());
    assert.equal(await page.evaluate(() => window.rivulet.stats().preset), 'gpu');
    const v = await page.evaluate(() => window.rivulet.values());
    assert.equal(v.particle_spacing, Number(gpuPresets.pressure_wave_2d.particle_spacing));
    assert.match(page.url(), /preset=gpu/);
    assert.deepEqual(page.errors, []);
    await page.close();
    const bad = await openPage(browser.context, `${server.url}?backend=webgpu&preset=huge`);
    assert.match(await bad.textContent('#error'), /preset=huge: .*small, gpu/);
    assert.equal(await bad.evaluate(() => window.rivulet.stats().preset), 'small');
    await bad.close();
  });
});

describe('WebGPU benchmark', () => {
  const run = promisify(execFile);
  const bench = join(root, 'web', 'tools', 'bench-web.mjs');
  const tiny = ['--backend', 'webgpu', '--sizes', '200', '--steps', '2', '--repeats', '1', '--warmup', '1'];

  it('prints steps/s and particle-steps/s with the adapter', async () => {
    const { stdout } = await run(process.execPath, [bench, ...tiny], { timeout: 120000 });
    const row = stdout.split('\n').find((l) => /^\| \d+ \|/.test(l));
    assert.ok(row, `no table row in:\n${stdout}`);
    const [particles, , adapter, rate, particleRate] = row.split('|').slice(1, 6).map((c) => c.trim());
    assert.match(adapter, /swiftshader/i);
    assert.ok(Number(particles) > 0 && Number(rate) > 0, row);
    // particle-steps/s is particles x steps/s; both rates are printed to three digits, 0.5% each at most.
    assert.ok(Math.abs(Number(particleRate) / (Number(particles) * Number(rate)) - 1) < 0.011, row);
  });

  it('fails naming the notice when the page falls back to WebAssembly', async () => {
    await assert.rejects(run(process.execPath, [bench, ...tiny], { timeout: 120000, env: { ...process.env, RIVULET_BENCH_SOLVER: 'iisph' } }),
      (e) => e.code === 1 && /not WebGPU: .*solver iisph/.test(e.stderr));
  });
});
