// The URL state format (web/js/url.js): --set paths plus `scene`, the page's view.* keys, and the text of
// values as the CLI's --set reads them.
import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import { formatQuery, parseQuery, valueText } from '../../web/js/url.js';

describe('URL state', () => {
  it('splits scene, core overrides, view settings and build', () => {
    const q = parseQuery('?scene=dam_break_2d&solver.name=wcsph&particle_spacing=0.004&view.field=pressure&build=single');
    assert.equal(q.scene, 'dam_break_2d');
    assert.equal(q.build, 'single');
    assert.deepEqual([...q.overrides], [['solver.name', 'wcsph'], ['particle_spacing', '0.004']]);
    assert.deepEqual(q.view, { 'view.field': 'pressure' });
  });

  it('writes a query that reads back to the same state, with readable vectors', () => {
    const state = { scene: 'drop_2d', overrides: new Map([['gravity', '[0,-5]'], ['fluid.eos.name', 'linear']]),
                    view: { 'view.colormap': 'turbo' }, build: null };
    const text = formatQuery(state);
    assert.equal(text, '?scene=drop_2d&gravity=[0,-5]&fluid.eos.name=linear&view.colormap=turbo');
    const back = parseQuery(text);
    assert.equal(back.scene, 'drop_2d');
    assert.deepEqual([...back.overrides], [...state.overrides]);
    assert.deepEqual(back.view, state.view);
  });

  it('escapes what must be escaped', () => {
    const text = formatQuery({ scene: 'a b', overrides: new Map([['description', 'x&y=z']]), view: {} });
    const back = parseQuery(text);
    assert.equal(back.scene, 'a b');
    assert.equal(back.overrides.get('description'), 'x&y=z');
  });

  it('formats values as --set text', () => {
    assert.equal(valueText('wcsph'), 'wcsph');
    assert.equal(valueText(0.004), '0.004');
    assert.equal(valueText(1e-7), '1e-7');
    assert.equal(valueText(true), 'true');
    assert.equal(valueText([0, -9.81]), '[0,-9.81]');
  });
});
