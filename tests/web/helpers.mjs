// Shared pieces of the browser tests: the app's server (with or without COOP/COEP), Debian's Chromium
// through playwright-core, console-error collection and pixel captures of the WebGL canvas.
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
export const root = resolve(here, '..', '..');
export const webRoot = join(root, 'build', 'web');
export const artifacts = join(root, 'build', 'test-artifacts', 'web');
mkdirSync(artifacts, { recursive: true });

const { chromium } = await import(join(root, 'web', 'node_modules', 'playwright-core', 'index.mjs'));
const { serve } = await import(join(root, 'web', 'server.mjs'));

/// Flags for a reproducible headless Chromium on a build machine (no GPU: WebGL2 runs on SwiftShader).
export const chromiumArgs = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

/// Chromium's flags with its software WebGPU adapter (SwiftShader) in place of --disable-gpu.
export const webgpuArgs = [...chromiumArgs.filter((f) => f !== '--disable-gpu'), '--enable-unsafe-webgpu',
  '--enable-unsafe-swiftshader', '--use-webgpu-adapter=swiftshader'];

/// Starts the static server on a free port; `isolation` sends COOP/COEP. Returns {url, close}.
export async function startServer(isolation) {
  const server = await serve({ root: webRoot, port: 0, host: '127.0.0.1', isolation });
  const { port } = server.address();
  return { url: `http://127.0.0.1:${port}/`, close: () => new Promise((r) => server.close(r)) };
}

/// Launches Chromium with a fresh profile (flags `args`, default chromiumArgs). Returns {context, close}.
export async function launch(viewport = { width: 1100, height: 700 }, args = chromiumArgs) {
  const profile = mkdtempSync(join(tmpdir(), 'rivulet-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args,
    viewport,
    deviceScaleFactor: 1,
  });
  return {
    context,
    close: async () => {
      await context.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}

/// Opens a page and records console errors and uncaught exceptions into `page.errors`.
export async function openPage(context, url) {
  const page = await context.newPage();
  page.errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') page.errors.push(`console.error: ${m.text()}`);
  });
  page.on('pageerror', (e) => page.errors.push(`uncaught: ${e.message}`));
  page.on('crash', () => page.errors.push('page crashed'));
  await page.goto(url);
  await page.waitForFunction(() => window.rivulet && window.rivulet.ready, null, { timeout: 30000 });
  await page.evaluate(() => window.rivulet.ready);
  return page;
}

/// Waits until the simulation has taken `steps` more steps than now.
export async function waitSteps(page, steps, timeout = 30000) {
  const start = await page.evaluate(() => window.rivulet.stats().step);
  await page.waitForFunction((s) => window.rivulet.stats().step >= s, start + steps, { timeout, polling: 50 });
}

/// Waits for n animation frames (so a new frame from the worker has been drawn).
export async function frames(page, n = 4) {
  await page.evaluate((k) => new Promise((resolve) => {
    let left = k;
    const f = () => (--left <= 0 ? resolve() : requestAnimationFrame(f));
    requestAnimationFrame(f);
  }), n);
}

/// The WebGL canvas (only the simulation picture, no HTML overlays) downsampled to w x h RGB bytes.
export async function canvasPixels(page, w = 160, h = 100) {
  const data = await page.evaluate(([cw, ch]) => {
    const src = document.getElementById('view');
    const c = document.createElement('canvas');
    c.width = cw;
    c.height = ch;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0, cw, ch);
    const img = g.getImageData(0, 0, cw, ch).data;
    const rgb = new Array(cw * ch * 3);
    for (let i = 0, j = 0; i < img.length; i += 4) {
      rgb[j++] = img[i];
      rgb[j++] = img[i + 1];
      rgb[j++] = img[i + 2];
    }
    return rgb;
  }, [w, h]);
  return { w, h, data: Uint8Array.from(data) };
}

/// Fraction of pixels whose colour differs by more than `threshold` (max over channels, 0..255).
export function differingFraction(a, b, threshold = 24) {
  let n = 0;
  const px = a.data.length / 3;
  for (let i = 0; i < px; ++i) {
    const d = Math.max(Math.abs(a.data[3 * i] - b.data[3 * i]), Math.abs(a.data[3 * i + 1] - b.data[3 * i + 1]),
                       Math.abs(a.data[3 * i + 2] - b.data[3 * i + 2]));
    if (d > threshold) ++n;
  }
  return n / px;
}

/// Fraction of pixels that are not the background (the liquid and walls drawn at all).
export function coveredFraction(a) {
  let n = 0;
  const px = a.data.length / 3;
  for (let i = 0; i < px; ++i) {
    if (a.data[3 * i] + a.data[3 * i + 1] + a.data[3 * i + 2] > 3 * 40) ++n;
  }
  return n / px;
}

/// Saves a full-page screenshot as a test artefact.
export async function shot(page, name) {
  const path = join(artifacts, `${name}.png`);
  await page.screenshot({ path });
  return path;
}

/// Writes a JSON artefact (numbers behind a test).
export function record(name, value) {
  writeFileSync(join(artifacts, `${name}.json`), JSON.stringify(value, null, 1));
}
