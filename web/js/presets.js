// Interactive defaults: overrides applied on top of a shipped scene when the page opens it (the URL can
// override each one, and the page writes them into the URL so a shared link is exact). The shipped scenes
// are tuned for validation (fine resolution); in the browser a liquid should move at its natural pace, so
// the scenes run coarser here and with DFSPH, whose CFL step (~1.4 ms at 8 mm) is ~13x WCSPH's (~0.1 ms
// with c0 = 30 m/s): natively 0.67 ms per step at 648 particles, a real-time factor of ~2 on one core,
// against ~0.36 for WCSPH. pressure_wave_2d stays on WCSPH: it is the original demo, whose point is
// the pressure waves a weakly compressible fluid rings with (switch the solver to see them vanish).
// Values are --set overrides, checked by the core like any other. Measured on the 2-core reference
// machine: see docs/benchmarks-web.md.
const dfsph = 'dfsph';
export const presets = {
  dam_break_2d: { particle_spacing: '0.008', 'solver.name': dfsph },
  double_dam_break_2d: { particle_spacing: '0.008', 'solver.name': dfsph },
  drop_2d: { particle_spacing: '0.008', 'solver.name': dfsph },
  drop_zero_g_2d: { 'solver.name': dfsph },
  hydrostatic_2d: { particle_spacing: '0.008', 'solver.name': dfsph },
  obstacle_2d: { particle_spacing: '0.008', 'solver.name': dfsph },
  pressure_wave_2d: { particle_spacing: '0.008' },
  dam_break_3d: { particle_spacing: '0.0146', 'solver.name': dfsph },
  dam_break_3d_small: { 'solver.name': dfsph },
};

/// GPU-sized presets: the page opens a scene with these instead when it steps on the WebGPU backend with a
/// hardware adapter (presetKind). About 40k fluid particles in 2D and 100k in 3D (the counts: docs/web.md),
/// with DFSPH as the small presets. pressure_wave_2d stays on WCSPH; drop_zero_g_2d and the small 3D dam break
/// keep the presets above.
export const gpuPresets = {
  dam_break_2d: { particle_spacing: '0.001', 'solver.name': dfsph },
  double_dam_break_2d: { particle_spacing: '0.0017', 'solver.name': dfsph },
  drop_2d: { particle_spacing: '0.0012', 'solver.name': dfsph },
  hydrostatic_2d: { particle_spacing: '0.001', 'solver.name': dfsph },
  obstacle_2d: { particle_spacing: '0.0014', 'solver.name': dfsph },
  pressure_wave_2d: { particle_spacing: '0.0018' },
  dam_break_3d: { particle_spacing: '0.004', 'solver.name': dfsph },
};

/// The values of the URL's `preset` key: `small` (the presets above), `gpu` (gpuPresets where a scene has them).
export const presetKinds = ['small', 'gpu'];

/// Which presets the page opens scenes with: `requested` (the URL's `preset`) when given, else 'gpu' when the
/// WebGPU backend was asked for and the adapter is a hardware one, else 'small' (software adapters such as
/// SwiftShader run a few steps per second at 10k particles: docs/benchmarks-web.md). Throws on an unknown
/// `requested`, naming the valid values.
export function presetKind({ backend, adapter, software, requested }) {
  if (requested !== null && requested !== undefined) {
    if (!presetKinds.includes(requested)) {
      throw new Error(`preset=${requested}: unknown preset; valid values: ${presetKinds.join(', ')}`);
    }
    return requested;
  }
  return backend === 'webgpu' && adapter && !software ? 'gpu' : 'small';
}

/// The overrides the page applies to scene `name` for preset kind `kind` ('small' or 'gpu').
export function presetFor(name, kind) {
  return (kind === 'gpu' && gpuPresets[name]) || presets[name] || {};
}

/// The scene the page opens when the URL names none.
export const defaultScene = 'dam_break_2d';
