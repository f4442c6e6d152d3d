// Colour maps as 256-entry RGBA tables (uploaded once as a 256x1 texture; the shaders look colours up).
//   coolwarm: diverging blue - light grey - red (Moreland 2009), for fields centred on a value (density on
//            rest density, dynamic pressure on zero: the centre is grey);
//   classic: the original demo's blue-to-red (low values blue, high values red);
//   viridis: perceptually uniform, colour-blind safe (van der Walt & Smith 2015), polynomial fit;
//   turbo:   a smooth rainbow (Mikhailov 2019), polynomial fit.

const clamp01 = (x) => Math.min(1, Math.max(0, x));

/// Colour at t in [0, 1] as [r, g, b] in [0, 1].
const coolwarmStops = [
  [0.0, [0.2298, 0.2987, 0.7537]],
  [0.25, [0.5543, 0.6900, 0.9955]],
  [0.5, [0.8650, 0.8650, 0.8650]],
  [0.75, [0.9566, 0.5980, 0.4773]],
  [1.0, [0.7057, 0.0156, 0.1502]],
];

const maps = {
  coolwarm: (t) => {
    let k = 1;
    while (k < coolwarmStops.length - 1 && t > coolwarmStops[k][0]) ++k;
    const [t0, c0] = coolwarmStops[k - 1];
    const [t1, c1] = coolwarmStops[k];
    const u = clamp01((t - t0) / (t1 - t0));
    return [0, 1, 2].map((i) => c0[i] + u * (c1[i] - c0[i]));
  },
  classic: (t) => [t, 0.15 * (1 - Math.abs(2 * t - 1)), 1 - t],
  viridis: (t) => {
    const c = [
      [0.2777273272234177, 0.005407344544966578, 0.3340998053353061],
      [0.1050930431085774, 1.404613529898575, 1.384590162594685],
      [-0.3308618287255563, 0.214847559468213, 0.09509516302823659],
      [-4.634230498983486, -5.799100973351585, -19.33244095627987],
      [6.228269936347081, 14.17993336680509, 56.69055260068105],
      [4.776384997670288, -13.74514537774601, -65.35303263337234],
      [-5.435455855934631, 4.645852612178535, 26.3124352495832],
    ];
    return [0, 1, 2].map((k) => {
      let v = c[6][k];
      for (let i = 5; i >= 0; --i) v = c[i][k] + t * v;
      return v;
    });
  },
  turbo: (t) => {
    const r = [0.13572138, 4.6153926, -42.66032258, 132.13108234, -152.94239396, 59.28637943];
    const g = [0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604];
    const b = [0.1066733, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973];
    const poly = (c) => c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
    return [poly(r), poly(g), poly(b)];
  },
};

/// Names of the colour maps, the default first.
export const colormapNames = ['coolwarm', 'classic', 'viridis', 'turbo'];

/// The colour map a page starts with.
export const defaultColormap = colormapNames[0];

/// The map as 256 RGBA bytes per entry (Uint8Array of 1024).
export function colormapTable(name) {
  const f = maps[name] || maps[defaultColormap];
  const out = new Uint8Array(256 * 4);
  for (let i = 0; i < 256; ++i) {
    const [r, g, b] = f(i / 255);
    out[i * 4] = Math.round(clamp01(r) * 255);
    out[i * 4 + 1] = Math.round(clamp01(g) * 255);
    out[i * 4 + 2] = Math.round(clamp01(b) * 255);
    out[i * 4 + 3] = 255;
  }
  return out;
}

/// CSS linear-gradient for a legend bar.
export function colormapGradient(name, stops = 16) {
  const table = colormapTable(name);
  const parts = [];
  for (let s = 0; s <= stops; ++s) {
    const i = Math.round((s / stops) * 255) * 4;
    parts.push(`rgb(${table[i]},${table[i + 1]},${table[i + 2]}) ${((s / stops) * 100).toFixed(1)}%`);
  }
  return `linear-gradient(to right, ${parts.join(', ')})`;
}
