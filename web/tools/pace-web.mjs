// Natural-pace benchmark: opens the page in Debian's Chromium (headless, software WebGL) with each build and
// scene, lets it run at its real-time pace, and prints the medians of the page's own live numbers (frames
// per second, steps per second, real-time factor = simulated seconds per wall second) over a window.
// A benchmark, not a test: the numbers depend on the machine and its load (docs/benchmarks-web.md).
//
//   node web/tools/pace-web.mjs                       # default scene (dam_break_2d), both builds
//   node web/tools/pace-web.mjs dam_break_2d drop_2d  # named scenes
//   SECONDS=10 node web/tools/pace-web.mjs
import { launch, openPage, startServer } from '../../tests/web/helpers.mjs';

const scenes = process.argv.slice(2).length ? process.argv.slice(2) : ['dam_break_2d'];
const seconds = Number(process.env.SECONDS || 8);
const median = (a) => {
  const s = [...a].sort((x, y) => x - y);
  return s.length ? s[Math.floor(s.length / 2)] : NaN;
};

const rows = [];
for (const isolation of [true, false]) {
  const server = await startServer(isolation);
  const browser = await launch();
  try {
    for (const scene of scenes) {
      const page = await openPage(browser.context, `${server.url}?scene=${scene}`);
      await page.waitForTimeout(2000);  // warm-up: JIT, first frames, the live numbers' averaging window
      const samples = [];
      for (let k = 0; k < seconds * 2; ++k) {
        await page.waitForTimeout(500);
        samples.push(await page.evaluate(() => window.rivulet.stats()));
      }
      const last = samples[samples.length - 1];
      rows.push({
        build: last.build, scene, solver: last.solver, particles: last.particles,
        fps: median(samples.map((s) => s.fps)),
        stepsPerSecond: median(samples.map((s) => s.stepsPerSecond)),
        realTimeFactor: median(samples.map((s) => s.realTimeFactor)),
        dt: median(samples.map((s) => s.dt)),
        errors: page.errors.length,
      });
      await page.close();
    }
  } finally {
    await browser.close();
    await server.close();
  }
}
console.log('| build | scene | solver | fluid particles | fps | steps/s | real-time factor | dt (ms) |');
console.log('| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |');
for (const r of rows) {
  console.log(`| ${r.build} | ${r.scene} | ${r.solver} | ${r.particles} | ${r.fps.toFixed(0)} | ${r.stepsPerSecond.toFixed(0)} | ${r.realTimeFactor.toFixed(2)} | ${(r.dt * 1000).toFixed(2)} |`);
}
console.log(JSON.stringify(rows));
