// Benchmark worker for bench.html: loads a scene into the WebAssembly core and times batches of steps.
'use strict';
self.onmessage = async (e) => {
  const m = e.data;
  try {
    const base = new URL('../wasm/', self.location.href).href;
    const script = `${base}rivulet-${m.variant}.js`;
    importScripts(script);
    const M = await self.createRivulet({ locateFile: (p) => base + p, mainScriptUrlOrBlob: script });
    const sim = new M.WebSimulation();
    const overrides = [...(m.overrides || [])];
    if (m.spacing) overrides.push(`particle_spacing=${m.spacing}`);
    const err = sim.load(m.text, `${m.scene}.json`, overrides.join('\n'));
    if (err) throw new Error(err);
    sim.stepN(m.warmup);
    const rates = [];
    for (let r = 0; r < m.repeats; ++r) {
      const t0 = performance.now();
      const n = sim.stepN(m.steps);
      const ms = performance.now() - t0;
      if (n < m.steps) throw new Error(`stopped after ${n} steps: ${sim.error()}`);
      rates.push((n * 1000) / ms);
    }
    const sorted = rates.slice().sort((a, b) => a - b);
    self.postMessage({
      build: M.buildVariant(), threads: sim.threadCount(), scene: m.scene, spacing: sim.particleSpacing(),
      particles: sim.count(), boundary: sim.boundaryCount(), steps: m.steps, repeats: m.repeats,
      stepsPerSecond: sorted[Math.floor(sorted.length / 2)], all: rates, time: sim.time(),
    });
  } catch (err) {
    self.postMessage({ error: err.message || String(err) });
  }
};
