// Shareable state in the URL query. Keys are the CLI's --set paths (particle_spacing, solver.name,
// fluid.viscosity.alpha, ...) plus `scene`; the page's own settings use the `view.` prefix (view.field,
// view.colormap, view.style, view.range), `build` forces the single or threads module, `backend`
// chooses who steps the scene (webgpu, the default where an adapter exists, or wasm) and `preset` the
// scenes' presets (small or gpu; web/js/presets.js).
//     /?scene=dam_break_2d&solver.name=wcsph&particle_spacing=0.004&view.field=pressure

/// Keys the front end handles itself (not passed to the core).
export const viewKeys = ['view.field', 'view.colormap', 'view.style', 'view.range', 'view.points'];

/// Splits a query string into {scene, build, backend, preset, overrides: Map(path -> text), view: {key: text}}.
export function parseQuery(search) {
  const params = new URLSearchParams(search);
  const out = { scene: null, build: null, backend: null, preset: null, overrides: new Map(), view: {} };
  for (const [key, value] of params) {
    if (key === 'scene') out.scene = value;
    else if (key === 'build') out.build = value;
    else if (key === 'backend') out.backend = value;
    else if (key === 'preset') out.preset = value;
    else if (key.startsWith('view.')) out.view[key] = value;
    else if (key) out.overrides.set(key, value);
  }
  return out;
}

/// The query string for a state ({scene, build, backend, preset, overrides, view}), in a stable order.
export function formatQuery({ scene, build, backend, preset, overrides, view }) {
  const parts = [];
  const enc = (s) => encodeURIComponent(s).replace(/%2C/g, ',').replace(/%5B/g, '[').replace(/%5D/g, ']');
  if (scene) parts.push(`scene=${enc(scene)}`);
  for (const [k, v] of overrides) parts.push(`${k}=${enc(v)}`);
  for (const [k, v] of Object.entries(view || {})) if (v !== undefined && v !== null && v !== '') parts.push(`${k}=${enc(v)}`);
  if (build) parts.push(`build=${enc(build)}`);
  if (backend) parts.push(`backend=${enc(backend)}`);
  if (preset) parts.push(`preset=${enc(preset)}`);
  return parts.length ? `?${parts.join('&')}` : '';
}

/// A JavaScript value as --set text: strings as they are, everything else as JSON.
export function valueText(value) {
  if (typeof value === 'string') return value;
  if (Array.isArray(value)) return `[${value.map((x) => Number(x)).join(',')}]`;
  return JSON.stringify(value);
}
