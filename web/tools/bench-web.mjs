// Benchmark (not a test): simulation steps per second of the 2D dam break in headless Chromium. With
// `--backend wasm` (the default): at ~10k, 20k and 40k particles, threads and single-threaded WebAssembly
// builds, against the native CLI (`rivulet bench`, 1 and 2 threads) on the same scenes in the same run. With
// `--backend webgpu`: the page's WebGPU backend (`index.html?backend=webgpu`, Chromium's WebGPU flags with the
// SwiftShader software adapter unless `--adapter default`) at ~2.5k and 10k particles, as steps/s and
// particle-steps/s with the adapter's name. Prints a Markdown section.
//
//     node web/tools/bench-web.mjs [--backend wasm|webgpu] [--adapter swiftshader|default] [--sizes 10000,20000,40000]
//                                  [--steps 10] [--repeats 5] [--warmup 5] [--out FILE]
//
// Needs build/web (make web; RIVULET_WEB_ROOT overrides it) and, for wasm, the native CLI (make build;
// RIVULET_BIN overrides its path).
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { cpus, tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const root = resolve(here, '..', '..');
const { chromium } = await import(join(root, 'web', 'node_modules', 'playwright-core', 'index.mjs'));
const { serve } = await import(join(root, 'web', 'server.mjs'));

const args = process.argv.slice(2);
const opt = (name, def) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 ? args[i + 1] : def;
};
const backend = opt('backend', 'wasm');
if (backend !== 'wasm' && backend !== 'webgpu') throw new Error(`--backend ${backend}: expected wasm or webgpu`);
const gpu = backend === 'webgpu';
// SwiftShader takes milliseconds per dispatch (docs/benchmarks-web.md), so the WebGPU series is smaller.
const defaultSizes = gpu ? '2500,10000' : '10000,20000,40000';
const sizes = opt('sizes', defaultSizes).split(',').map(Number);
const steps = Number(opt('steps', '10'));
const repeats = Number(opt('repeats', '5'));
const warmup = Number(opt('warmup', '5'));
const outFile = opt('out', null);
const scene = 'dam_break_2d';
// The series is WCSPH's unless RIVULET_BENCH_SOLVER names another (the scene's own solver is DFSPH): its step
// does the same work whatever the flow, so its figures compare across commits.
const solver = process.env.RIVULET_BENCH_SOLVER || 'wcsph';
// The column is a = 0.146 m wide and 2a high: N ~ 0.146 * 0.292 / spacing^2.
const spacingFor = (n) => Number(Math.sqrt((0.146 * 0.292) / n).toPrecision(3));

const nativeBin = process.env.RIVULET_BIN ||
  [join(root, 'build', 'bin', 'rivulet'), join(root, 'build-cli', 'bin', 'rivulet')].find((p) => existsSync(p));
if (!nativeBin && !gpu) throw new Error('native rivulet not found: run make build (or set RIVULET_BIN)');

function median(xs) {
  const s = xs.slice().sort((a, b) => a - b);
  return s[Math.floor(s.length / 2)];
}

function native(spacing, threads) {
  const rates = [];
  let particles = 0;
  for (let r = 0; r < repeats; ++r) {
    const out = execFileSync(nativeBin, ['bench', scene, '--set', `particle_spacing=${spacing}`, '--set', `solver.name=${solver}`, '--steps', String(steps),
      '--warmup', String(r === 0 ? warmup : 1), '--threads', String(threads), '--json'], { encoding: 'utf8' });
    const j = JSON.parse(out.trim().split('\n').pop());
    rates.push(j.steps / j.wall_seconds);
    particles = j.particles;
  }
  return { particles, stepsPerSecond: median(rates) };
}

const webRoot = process.env.RIVULET_WEB_ROOT || join(root, 'build', 'web');
const server = await serve({ root: webRoot, port: 0, host: '127.0.0.1', isolation: true });
const base = `http://127.0.0.1:${server.address().port}/`;
const profile = mkdtempSync(join(tmpdir(), 'rivulet-bench-'));
const commonArgs = ['--headless', '--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync'];
// WebGPU: the flags of tests/web/helpers.mjs (webgpuArgs), which force SwiftShader; `--adapter default`
// leaves the choice of adapter to Chromium.
// one and SwiftShader otherwise.
const adapterChoice = opt('adapter', 'swiftshader');
if (adapterChoice !== 'swiftshader' && adapterChoice !== 'default') {
  throw new Error(`--adapter ${adapterChoice}: expected swiftshader or default`);
}
const gpuArgs = ['--enable-unsafe-webgpu',
  ...(adapterChoice === 'swiftshader' ? ['--enable-unsafe-swiftshader', '--use-webgpu-adapter=swiftshader'] : [])];
const context = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true,
  args: [...commonArgs, ...(gpu ? gpuArgs : ['--disable-gpu'])],
});
const chromeVersion = context.browser()?.version() ?? 'chromium';

async function browser(spacing, build) {
  const page = await context.newPage();
  const q = `scene=${scene}&spacing=${spacing}&set=solver.name%3D${solver}&steps=${steps}&repeats=${repeats}&warmup=${warmup}&build=${build}`;
  await page.goto(`${base}bench.html?${q}`);
  await page.waitForFunction(() => window.benchResult, null, { timeout: 60000 });
  const r = await page.evaluate(() => window.benchResult);
  await page.close();
  if (r.build !== build) throw new Error(`asked for the ${build} build, got ${r.build}`);
  return r;
}

/// The page on the WebGPU backend: `steps` steps per batch (one page frame each), timed on the page from the
/// request to the step count's arrival, median of `repeats` batches after `warmup` steps. Throws, with the
/// page's notice, when the page runs the scene on WebAssembly instead.
async function webgpu(spacing) {
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  const q = `scene=${scene}&solver.name=${solver}&particle_spacing=${spacing}&backend=webgpu`;
  await page.goto(`${base}index.html?${q}`);
  await page.waitForFunction(() => window.rivulet && window.rivulet.ready, null, { timeout: 60000 });
  await page.evaluate(() => window.rivulet.ready);
  const s = await page.evaluate(() => window.rivulet.stats());
  if (s.backend !== 'webgpu') {
    await page.close();
    throw new Error(`the page ran ${scene} (${solver}, spacing ${spacing}) on ${s.backend}, not WebGPU: ` +
      `${s.notice || 'no notice'}${errors.length ? `; page errors: ${errors.join('; ')}` : ''}`);
  }
  const batch = (n) => page.evaluate((k) => new Promise((resolve, reject) => {
    const r = window.rivulet, target = r.stats().step + k, t0 = performance.now();
    r.step(k);
    const poll = () => {
      const st = r.stats();
      if (st.failed) reject(new Error(`the run stopped at step ${st.step}`));
      else if (st.step >= target) resolve((performance.now() - t0) / 1000);
      else setTimeout(poll, 2);
    };
    poll();
  }), n);
  await page.evaluate(() => window.rivulet.pause());
  if (warmup > 0) await batch(warmup);
  const rates = [];
  for (let r = 0; r < repeats; ++r) rates.push(steps / await batch(steps));
  const end = await page.evaluate(() => window.rivulet.stats());
  await page.close();
  if (errors.length) throw new Error(`page errors: ${errors.join('; ')}`);
  return { particles: end.particles, adapter: end.adapter, stepsPerSecond: median(rates) };
}

const rows = [];
for (const n of (gpu ? [] : sizes)) {
  const spacing = spacingFor(n);
  const threads = await browser(spacing, 'threads');
  const single = await browser(spacing, 'single');
  const n1 = native(spacing, 1);
  const n2 = native(spacing, 2);
  rows.push({ spacing, particles: threads.particles, boundary: threads.boundary, threads: threads.stepsPerSecond,
              single: single.stepsPerSecond, native1: n1.stepsPerSecond, native2: n2.stepsPerSecond });
  console.error(`bench: ${JSON.stringify(rows[rows.length - 1])}`);
}
const gpuRows = [];
try {
  for (const n of (gpu ? sizes : [])) {
    const spacing = spacingFor(n);
    gpuRows.push({ spacing, ...await webgpu(spacing) });
    console.error(`bench: ${JSON.stringify(gpuRows[gpuRows.length - 1])}`);
  }
} catch (e) {
  console.error(`bench-web: ${e.message}`);
  process.exitCode = 1;
}
await context.close();
rmSync(profile, { recursive: true, force: true });
server.close();
if (process.exitCode) process.exit();

const f = (x) => (x >= 100 ? x.toFixed(0) : x.toPrecision(3));
const cpu = cpus()[0]?.model ?? 'unknown CPU';
const wasmLines = () => [
  '## Browser (WebAssembly) versus native',
  '',
  `Measured ${new Date().toISOString().slice(0, 10)} on ${cpus().length} cores (${cpu}), ${chromeVersion} headless ` +
  '(`--disable-gpu`), Emscripten 3.1.6 (-O3; both builds `-msimd128 -mnontrapping-fptoint`, the core without ' +
  '`-fexceptions` and with `-mllvm -inline-threshold=1000`; threads build: `-pthread`, 2-thread job system; ' +
  'single build: serial job system), native CLI built by `make build` (Release). Command:',
  '',
  '    node web/tools/bench-web.mjs' + (sizes.join(',') !== defaultSizes ? ` --sizes ${sizes.join(',')}` : ''),
  '',
  `Scene \`${scene}\` with \`particle_spacing\` set for the particle count; steps/s is the median of ${repeats} ` +
  `batches of ${steps} steps after ${warmup} warm-up steps (the first steps of the collapse). The browser runs the ` +
  'core in a worker without drawing (`build/web/bench.html`); the native numbers come from `rivulet bench` ' +
  '(`--threads 1` and `--threads 2`) in the same run.',
  '',
  '| fluid particles | spacing (m) | wasm threads (steps/s) | wasm single (steps/s) | native 2 threads | native 1 thread | threads / native 2 | single / native 1 |',
  '| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |',
  ...rows.map((r) => `| ${r.particles} | ${r.spacing} | ${f(r.threads)} | ${f(r.single)} | ${f(r.native2)} | ${f(r.native1)} | ` +
    `${(r.threads / r.native2).toFixed(2)} | ${(r.single / r.native1).toFixed(2)} |`),
  '',
];
const gpuLines = () => [
  '## Browser (WebGPU)',
  '',
  `Measured ${new Date().toISOString().slice(0, 10)} on ${cpus().length} cores (${cpu}), ${chromeVersion} headless ` +
  `(\`${gpuArgs.join(' ')}\`), adapter: ${[...new Set(gpuRows.map((r) => r.adapter))].join(', ')}. Command:`,
  '',
  '    node web/tools/bench-web.mjs --backend webgpu' + (sizes.join(',') !== defaultSizes ? ` --sizes ${sizes.join(',')}` : '') +
    (adapterChoice !== 'swiftshader' ? ` --adapter ${adapterChoice}` : '') + (steps !== 10 ? ` --steps ${steps}` : '') +
    (repeats !== 5 ? ` --repeats ${repeats}` : '') + (warmup !== 5 ? ` --warmup ${warmup}` : ''),
  '',
  `Scene \`${scene}\` (${solver}) with \`particle_spacing\` set for the particle count, on the page ` +
  '(`index.html?backend=webgpu`, drawing each batch); steps/s is the median of ' +
  `${repeats} batches of ${steps} steps after ${warmup} warm-up steps, a batch timed from \`rivulet.step(n)\` ` +
  'to the step count on the page (one readback per batch).',
  '',
  '| fluid particles | spacing (m) | adapter | WebGPU (steps/s) | particle-steps/s |',
  '| ---: | ---: | --- | ---: | ---: |',
  ...gpuRows.map((r) => `| ${r.particles} | ${r.spacing} | ${r.adapter} | ${f(r.stepsPerSecond)} | ` +
    `${(r.particles * r.stepsPerSecond).toPrecision(3)} |`),
  '',
];
const lines = gpu ? gpuLines() : wasmLines();
const big = rows[rows.length - 1];
if (!gpu) lines.push(`Goal: 2D 40k particles at 60 steps/s in the browser and WebAssembly at no less than 0.6 of native. ` +
  `At ${big.particles} particles the threaded browser build runs ${f(big.threads)} steps/s ` +
  `(${(big.threads / 60 * 100).toFixed(0)}% of the goal), at ${(big.threads / big.native2).toFixed(2)} of native with 2 threads; ` +
  `the single build is at ${(big.single / big.native1).toFixed(2)} of native with 1 thread.`, '');
const text = lines.join('\n');
if (outFile) writeFileSync(outFile, text);
console.log(text);
