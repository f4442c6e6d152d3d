// Interactive defaults: overrides applied on top of a shipped scene when the page opens it (the URL can
// override each one, and the page writes them into the URL so a shared link is exact). The shipped scenes
// are tuned for validation (fine resolution); in the browser a liquid should move at its natural pace,
// so the 2D scenes are run coarser here. Values are --set overrides, checked by the core like any other.
// Measured on the 2-core reference machine: see docs/benchmarks-web.md.
export const presets = {
  dam_break_2d: { particle_spacing: '0.008' },
  double_dam_break_2d: { particle_spacing: '0.008' },
  drop_2d: { particle_spacing: '0.008' },
  hydrostatic_2d: { particle_spacing: '0.008' },
  obstacle_2d: { particle_spacing: '0.008' },
  pressure_wave_2d: { particle_spacing: '0.008' },
  dam_break_3d: { particle_spacing: '0.0146' },
};

/// The scene the page opens when the URL names none.
export const defaultScene = 'dam_break_2d';
