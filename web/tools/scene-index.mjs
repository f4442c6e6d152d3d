// Writes the index of shipped scenes (build/web/scenes/index.json) to stdout:
// [{"name", "description", "dimension"}] sorted by name, read from each scene's own JSON. Scenes with a mesh
// obstacle are left out: the WebAssembly build reads no mesh files (docs/obstacles.md).
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';

const dir = process.argv[2];
if (!dir) {
  console.error('usage: node scene-index.mjs SCENES_DIR');
  process.exit(2);
}
const scenes = [];
for (const file of readdirSync(dir).sort()) {
  if (!file.endsWith('.json') || file === 'index.json') continue;
  let scene;
  try {
    scene = JSON.parse(readFileSync(join(dir, file), 'utf8'));
  } catch (e) {
    console.error(`scene-index: ${file}: ${e.message}`);
    process.exit(1);
  }
  if ((scene.obstacles ?? []).some((o) => o.shape === 'mesh')) continue;
  scenes.push({ name: file.replace(/\.json$/, ''), description: scene.description ?? '', dimension: scene.dimension ?? 2 });
}
process.stdout.write(JSON.stringify(scenes, null, 1) + '\n');
