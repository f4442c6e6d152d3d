// End-to-end tests of the browser app in Debian's Chromium (playwright-core), against build/web/ served
// once with COOP/COEP (threads build) and once without (single-threaded fallback). Screenshots go to
// build/test-artifacts/web/. Run through scripts/test-web.sh.
import assert from 'node:assert/strict';
import { after, before, describe, it } from 'node:test';
import {
  canvasPixels, coveredFraction, differingFraction, frames, launch, openPage, record, shot, startServer, waitSteps,
} from './helpers.mjs';

let isolated, plain, browser;

before(async () => {
  isolated = await startServer(true);
  plain = await startServer(false);
  browser = await launch();
});

after(async () => {
  await browser?.close();
  await isolated?.close();
  await plain?.close();
});

const noErrors = (page) => assert.deepEqual(page.errors, [], `console errors:\n${page.errors.join('\n')}`);

describe('threads build (cross-origin isolated)', () => {
  let page;
  before(async () => {
    page = await openPage(browser.context, isolated.url);
  });
  after(async () => page?.close());

  it('loads the 2D dam break without console errors and runs the threads build', async () => {
    await waitSteps(page, 5);
    const s = await page.evaluate(() => window.rivulet.stats());
    for (const key of ['scene', 'solver', 'build', 'particles', 'step', 'time', 'dt', 'fps', 'stepsPerSecond',
      'realTimeFactor', 'densityErrorAvg', 'densityErrorMax']) {
      assert.ok(key in s, `stats() lacks ${key}`);
    }
    assert.equal(s.scene, 'dam_break_2d');
    assert.equal(s.build, 'threads');
    assert.equal(s.crossOriginIsolated, true);
    assert.ok(s.particles > 100, `particles: ${s.particles}`);
    assert.match(await page.textContent('#build'), /threads/);
    await shot(page, 'threads_dam_break_2d');
    noErrors(page);
  });

  it('advances the step counter and simulated time', async () => {
    const a = await page.evaluate(() => window.rivulet.stats());
    await waitSteps(page, 50);
    const b = await page.evaluate(() => window.rivulet.stats());
    assert.ok(b.step >= a.step + 50, `step ${a.step} -> ${b.step}`);
    assert.ok(b.time > a.time, `time ${a.time} -> ${b.time}`);
    assert.ok(b.dt > 0 && b.dt <= 2e-3, `dt ${b.dt}`);
    assert.ok(b.stepsPerSecond > 0, `stepsPerSecond ${b.stepsPerSecond}`);
    assert.ok(b.realTimeFactor > 0, `realTimeFactor ${b.realTimeFactor}`);
    assert.ok(b.fps > 1, `fps ${b.fps}`);
  });

  it('moves the particles: two pictures differ where the liquid is', async () => {
    await page.evaluate(() => window.rivulet.reset());
    await waitSteps(page, 5);
    const a = await canvasPixels(page);
    const t0 = (await page.evaluate(() => window.rivulet.stats())).time;
    await page.waitForFunction((t) => window.rivulet.stats().time > t + 0.05, t0, { timeout: 60000, polling: 100 });
    await frames(page);
    const b = await canvasPixels(page);
    await shot(page, 'threads_dam_break_2d_later');
    const diff = differingFraction(a, b);
    record('particles_move', { diff, covered: coveredFraction(a) });
    // The collapsing column sweeps several percent of the picture in 0.05 s of simulated time; a frozen or
    // blank picture gives 0.
    assert.ok(coveredFraction(a) > 0.05, `little is drawn: ${coveredFraction(a)}`);
    assert.ok(diff > 0.005, `pictures differ in only ${(diff * 100).toFixed(2)}% of pixels`);
  });

  it('switching the colour field changes the picture (same positions, paused)', async () => {
    await page.evaluate(() => window.rivulet.pause());
    await frames(page, 6);
    const a = await canvasPixels(page);
    await page.evaluate(() => window.rivulet.set('view.field', 'speed'));
    await frames(page, 6);
    const b = await canvasPixels(page);
    const s = await page.evaluate(() => window.rivulet.stats());
    assert.equal(s.field, 'speed');
    await shot(page, 'threads_field_speed');
    await page.evaluate(() => window.rivulet.set('view.field', 'pressure'));
    await frames(page, 6);
    const c = await canvasPixels(page);
    await shot(page, 'threads_field_pressure');
    record('field_switch', { densityToSpeed: differingFraction(a, b), speedToPressure: differingFraction(b, c) });
    assert.ok(differingFraction(a, b) > 0.01, 'density -> speed did not change the picture');
    assert.ok(differingFraction(b, c) > 0.01, 'speed -> pressure did not change the picture');
    await page.evaluate(() => window.rivulet.set('view.field', 'dynamic_pressure'));
    await frames(page, 6);
    await shot(page, 'threads_field_dynamic_pressure');
    assert.ok(differingFraction(c, await canvasPixels(page)) > 0.01, 'pressure -> dynamic pressure did not change the picture');
    await page.evaluate(() => window.rivulet.set('view.field', 'pressure'));
    await frames(page, 6);
    await page.evaluate(() => window.rivulet.set('view.colormap', 'viridis'));
    await frames(page, 6);
    const d = await canvasPixels(page);
    assert.ok(differingFraction(c, d) > 0.01, 'coolwarm -> viridis did not change the picture');
    await page.evaluate(() => window.rivulet.set('view.style', 'continuous'));
    await frames(page, 6);
    const e = await canvasPixels(page);
    await shot(page, 'threads_continuous_pressure');
    assert.ok(differingFraction(d, e) > 0.01, 'particles -> continuous field did not change the picture');
    assert.ok(coveredFraction(e) > 0.05, 'continuous field view is empty');
    await page.evaluate(() => window.rivulet.set('view.style', 'liquid'));
    await frames(page, 6);
    const g = await canvasPixels(page);
    await shot(page, 'threads_liquid_2d_pressure');
    record('liquid_2d', { diffFromParticles: differingFraction(d, g), coveredParticles: coveredFraction(d), covered: coveredFraction(g) });
    // The filled surface closes the gaps between the particle dots, so it covers at least as much as the
    // dots (less a margin for the outline), and no more than the tank.
    assert.ok(differingFraction(d, g) > 0.01, 'particles -> liquid did not change the picture');
    assert.ok(coveredFraction(g) > 0.9 * coveredFraction(d) && coveredFraction(g) < 0.9, `2D liquid covers ${coveredFraction(g)}`);
    await page.evaluate(async () => {
      await window.rivulet.set('view.style', 'particles');
      await window.rivulet.set('view.colormap', 'coolwarm');
      await window.rivulet.set('view.field', 'density');
      window.rivulet.resume();
    });
    noErrors(page);
  });

  it('builds the parameter controls from the core declarations', async () => {
    const { params, solvers } = await page.evaluate(() => ({
      params: window.rivulet.parameters().parameters,
      solvers: window.rivulet.solvers().map((s) => s.name),
    }));
    const wanted = ['particle_spacing', 'gravity', 'solver.name', 'solver.cfl', 'fluid.eos.name',
      'fluid.eos.speed_of_sound', 'fluid.viscosity.model', 'fluid.viscosity.alpha', 'fluid.kernel.name'];
    for (const path of wanted) {
      const decl = params.find((p) => p.path === path);
      assert.ok(decl, `the core declares no ${path}`);
      // Each control carries its declaration's path and doc as a tooltip.
      const n = await page.locator(`[title^="${path}: ${decl.doc.slice(0, 20).replace(/"/g, '\\"')}"]`).count();
      assert.ok(n >= 1, `no control for ${path}`);
    }
    const options = await page.locator('[title^="solver.name:"] select option').allTextContents();
    assert.deepEqual(options.sort(), solvers.slice().sort());
  });

  it('runs every registered solver', async () => {
    const solvers = await page.evaluate(() => window.rivulet.solvers().map((s) => s.name));
    assert.ok(solvers.includes('wcsph'), `solvers: ${solvers}`);
    for (const name of solvers) {
      await page.evaluate((n) => window.rivulet.set('solver.name', n), name);
      await waitSteps(page, 5);
      const s = await page.evaluate(() => window.rivulet.stats());
      assert.equal(s.solver, name);
      assert.equal(s.failed, null, `${name}: ${s.failed}`);
    }
    await page.evaluate(() => window.rivulet.set('solver.name', 'wcsph'));
    noErrors(page);
  });

  it('loads every shipped scene, 2D and 3D, and steps it', async () => {
    const scenes = await page.evaluate(() => window.rivulet.scenes());
    assert.ok(scenes.length >= 6, `scenes: ${scenes.map((s) => s.name)}`);
    const seen = {};
    for (const { name, dimension } of scenes) {
      await page.evaluate((n) => window.rivulet.load(n), name);
      await waitSteps(page, 3, 60000);
      await frames(page, 3);
      const s = await page.evaluate(() => window.rivulet.stats());
      assert.equal(s.scene, name);
      assert.equal(s.dimension, dimension);
      assert.ok(s.particles > 0);
      const px = await canvasPixels(page);
      assert.ok(coveredFraction(px) > 0.01, `${name}: nothing drawn`);
      await shot(page, `scene_${name}`);
      seen[name] = { particles: s.particles, covered: coveredFraction(px) };
    }
    record('scenes', seen);
    noErrors(page);
  });

  it('orbits the 3D camera with a drag', async () => {
    const scenes = await page.evaluate(() => window.rivulet.scenes());
    const three = scenes.find((s) => s.dimension === 3);
    assert.ok(three, 'no 3D scene shipped');
    await page.evaluate((n) => window.rivulet.load(n), three.name);
    await page.evaluate(() => window.rivulet.pause());
    await frames(page, 4);
    const a = await canvasPixels(page);
    const box = await page.locator('#view').boundingBox();
    await page.mouse.move(box.x + box.width * 0.4, box.y + box.height * 0.5);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.6, box.y + box.height * 0.45, { steps: 8 });
    await page.mouse.up();
    await frames(page, 4);
    const b = await canvasPixels(page);
    await shot(page, 'scene_3d_orbited');
    assert.ok(differingFraction(a, b) > 0.01, 'the 3D view did not change after an orbit drag');
    await page.evaluate(() => window.rivulet.set('view.style', 'liquid'));
    await frames(page, 4);
    const c = await canvasPixels(page);
    await shot(page, 'scene_3d_liquid');
    await page.evaluate(() => window.rivulet.set('view.style', 'particles'));
    record('liquid_3d', { diffFromParticles: differingFraction(b, c), coveredParticles: coveredFraction(b), covered: coveredFraction(c) });
    // The surface replaces the shaded spheres (a changed picture) and adds the floor under the tank: it
    // covers at least what the spheres did, and not the whole canvas.
    assert.ok(differingFraction(b, c) > 0.01, 'particles -> 3D liquid did not change the picture');
    assert.ok(coveredFraction(c) > 0.9 * coveredFraction(b) && coveredFraction(c) < 0.9, `3D liquid covers ${coveredFraction(c)}`);
    await page.evaluate(() => window.rivulet.resume());
    noErrors(page);
  });

  it('a drag pushes the particles near the pointer along with it', async () => {
    await page.evaluate(() => window.rivulet.load('hydrostatic_2d'));
    await waitSteps(page, 20);
    const before = await page.evaluate(() => window.rivulet.particles());
    const dim = before.dimension;
    // Centre of the liquid, and its position on screen.
    let cx = 0, cy = 0, ymax = -Infinity;
    for (let i = 0; i < before.count; ++i) {
      cx += before.positions[i * dim];
      ymax = Math.max(ymax, before.positions[i * dim + 1]);
    }
    cx /= before.count;
    cy = ymax * 0.6;
    const radius = 0.04;
    await page.evaluate((r) => window.rivulet.set('pointer.radius', r), radius);
    const [sx, sy] = await page.evaluate(([x, y]) => window.rivulet.toScreen(x, y), [cx, cy]);
    const [ex] = await page.evaluate(([x, y]) => window.rivulet.toScreen(x, y), [cx + 0.06, cy]);
    const box = await page.locator('#view').boundingBox();
    const meanVx = (p, x0, y0, inside) => {
      let s = 0, n = 0;
      for (let i = 0; i < p.count; ++i) {
        const dx = p.positions[i * dim] - x0, dy = p.positions[i * dim + 1] - y0;
        const near = dx * dx + dy * dy < radius * radius;
        if (near === inside) {
          s += p.velocities[i * dim];
          ++n;
        }
      }
      return { vx: n ? s / n : 0, n };
    };
    const still = meanVx(before, cx, cy, true);
    // One step per frame while dragging: at the page's real-time pace a frame covers up to ~16 ms of
    // simulated time (DFSPH steps of 2 ms), so mouse moves between polls would see the pointer stand still
    // for most of the drag; with one step per frame the drag's speed in simulated time is the same on a
    // fast or a loaded machine.
    await page.evaluate(() => window.rivulet.set('run.stepsPerFrame', 1));
    await page.mouse.move(box.x + sx, box.y + sy);
    await page.mouse.down();
    const steps = 12;
    // Move in steps, each once the simulation has advanced 2.5 ms: the drag then lasts 30 ms of simulated
    // time however fast this machine steps (the pointer's velocity is measured in simulated time).
    for (let k = 1; k <= steps; ++k) {
      await page.mouse.move(box.x + sx + ((ex - sx) * k) / steps, box.y + sy);
      const t = await page.evaluate(() => window.rivulet.stats().time);
      await page.waitForFunction((t0) => window.rivulet.stats().time > t0 + 0.0025, t, { timeout: 30000, polling: 20 });
    }
    const during = await page.evaluate(() => window.rivulet.particles());
    await page.mouse.up();
    await page.evaluate(() => window.rivulet.set('run.stepsPerFrame', 0));
    await shot(page, 'drag_hydrostatic');
    const near = meanVx(during, cx + 0.06, cy, true);
    const far = meanVx(during, cx + 0.06, cy, false);
    record('drag', { still, near, far, radius });
    // A rightward drag of 6 cm in about 30 ms of simulated time. In a closed, nearly incompressible tank the
    // surrounding liquid resists a local push (the node API test checks the force's size); here we ask that
    // the liquid under the pointer moves right, clearly faster than before and than the liquid elsewhere
    // (at rest up to settling noise of a few mm/s).
    assert.ok(near.n > 3, `only ${near.n} particles near the pointer`);
    assert.ok(near.vx > still.vx + 0.015, `near the pointer vx ${near.vx.toFixed(4)} m/s (before ${still.vx.toFixed(4)})`);
    assert.ok(near.vx > 3 * Math.abs(far.vx), `near vx ${near.vx.toFixed(4)} vs far vx ${far.vx.toFixed(4)}`);
    noErrors(page);
  });

  it('exports CSV and a PNG screenshot', async () => {
    const csv = await page.evaluate(() => window.rivulet.csv());
    const lines = csv.trim().split('\n');
    const s = await page.evaluate(() => window.rivulet.stats());
    assert.equal(lines[0], s.dimension === 2 ? 'x,y,vx,vy,density,pressure' : 'x,y,z,vx,vy,vz,density,pressure');
    assert.equal(lines.length - 1, s.particles);
    assert.ok(lines[1].split(',').every((v) => Number.isFinite(Number(v))), lines[1]);
    const png = await page.evaluate(() => window.rivulet.screenshot());
    assert.match(png, /^data:image\/png;base64,/);
    assert.ok(png.length > 2000);
  });
});

describe('URL state', () => {
  it('restores the scene, parameters and view from the query', async () => {
    const q = '?scene=drop_2d&particle_spacing=0.01&fluid.viscosity.alpha=0.05&solver.name=wcsph' +
      '&view.field=pressure&view.colormap=turbo&view.style=liquid';
    const page = await openPage(browser.context, isolated.url + q);
    await waitSteps(page, 3);
    const s = await page.evaluate(() => window.rivulet.stats());
    const v = await page.evaluate(() => window.rivulet.values());
    assert.equal(s.scene, 'drop_2d');
    assert.equal(v.particle_spacing, 0.01);
    assert.equal(v['fluid.viscosity.alpha'], 0.05);
    assert.equal(v['solver.name'], 'wcsph');
    assert.equal(s.field, 'pressure');
    assert.equal(s.colormap, 'turbo');
    assert.equal(s.style, 'liquid');
    // The controls show the restored values.
    const spacingInput = page.locator('[title^="particle_spacing:"] input').last();
    assert.equal(Number(await spacingInput.inputValue()), 0.01);
    // A change is written back into the URL, so the link reproduces it.
    await page.evaluate(() => window.rivulet.set('fluid.eos.speed_of_sound', 40));
    const url = new URL(await page.evaluate(() => location.href));
    assert.equal(url.searchParams.get('fluid.eos.speed_of_sound'), '40');
    assert.equal(url.searchParams.get('particle_spacing'), '0.01');
    await shot(page, 'url_restored_drop_2d');
    noErrors(page);
    // Reopening that link gives the same values.
    const again = await openPage(browser.context, url.href);
    const v2 = await again.evaluate(() => window.rivulet.values());
    assert.equal(v2['fluid.eos.speed_of_sound'], 40);
    assert.equal(v2.particle_spacing, 0.01);
    noErrors(again);
    await again.close();
    await page.close();
  });

  it('reports a bad URL value with the core message (key, value, range) and still runs', async () => {
    const page = await openPage(browser.context, `${isolated.url}?scene=dam_break_2d&particle_spacing=-1`);
    const text = await page.textContent('#error');
    assert.match(text, /particle_spacing/);
    assert.match(text, /-1/);
    assert.match(text, /\(0, 1\]/);
    const s = await page.evaluate(() => window.rivulet.stats());
    assert.ok(s.step > 0);
    await shot(page, 'url_bad_value');
    noErrors(page);
    await page.close();
  });
});

describe('single-threaded build (served without COOP/COEP)', () => {
  it('runs the single build when the page is not cross-origin isolated', async () => {
    const page = await openPage(browser.context, plain.url);
    await waitSteps(page, 20);
    const s = await page.evaluate(() => window.rivulet.stats());
    assert.equal(s.crossOriginIsolated, false);
    assert.equal(s.build, 'single');
    assert.equal(s.scene, 'dam_break_2d');
    assert.match(await page.textContent('#build'), /single/);
    const a = await canvasPixels(page);
    const t0 = s.time;
    await page.waitForFunction((t) => window.rivulet.stats().time > t + 0.03, t0, { timeout: 60000, polling: 100 });
    await frames(page);
    const b = await canvasPixels(page);
    assert.ok(differingFraction(a, b) > 0.003, 'single build: picture did not change');
    await shot(page, 'single_dam_break_2d');
    noErrors(page);
    await page.close();
  });
});

describe('phone-sized screen', () => {
  it('fits a 390 x 800 screen with the panel collapsed', async () => {
    const phone = await launch({ width: 390, height: 800 });
    try {
      const page = await openPage(phone.context, isolated.url);
      await waitSteps(page, 5);
      const layout = await page.evaluate(() => ({
        scrollW: document.documentElement.scrollWidth,
        panelW: document.querySelector('#panel .lil-gui.lil-root').getBoundingClientRect().width,
        closed: document.querySelector('#panel .lil-gui.lil-root').classList.contains('lil-closed'),
        canvasW: document.getElementById('view').getBoundingClientRect().width,
      }));
      assert.ok(layout.scrollW <= 390, `page scrolls sideways: ${layout.scrollW}`);
      assert.ok(layout.closed, 'the control panel starts open on a phone');
      assert.ok(layout.panelW <= 390 * 0.8, `panel ${layout.panelW}px wide`);
      assert.equal(layout.canvasW, 390);
      await shot(page, 'phone_dam_break_2d');
      noErrors(page);
    } finally {
      await phone.close();
    }
  });
});
