// Bundles src/main.js (+ three) into one classic script dist/viewer.js and copies index.html.
import { build } from 'esbuild';
import { copyFileSync, mkdirSync, readFileSync, rmSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = dirname(fileURLToPath(import.meta.url));
const dist = join(root, 'dist');
const scriptLine = '<script src="viewer.js"></script>';

const html = readFileSync(join(root, 'index.html'), 'utf8');
const lines = html.split('\n').filter((l) => l.trim() === scriptLine);
if (lines.length !== 1 || html.split(scriptLine).length !== 2) {
  throw new Error(`index.html must contain the line ${scriptLine} exactly once`);
}

rmSync(dist, { recursive: true, force: true });
mkdirSync(dist, { recursive: true });
await build({
  entryPoints: [join(root, 'src/main.js')],
  outfile: join(dist, 'viewer.js'),
  bundle: true,
  format: 'iife',
  minify: true,
  target: ['es2020'],
  legalComments: 'none',
  logLevel: 'warning',
});
copyFileSync(join(root, 'index.html'), join(dist, 'index.html'));

// export-html inlines the bundle in a <script>: it must not close or comment out that element.
const bundle = readFileSync(join(dist, 'viewer.js'), 'utf8');
for (const bad of ['</script', '<!--']) {
  if (bundle.toLowerCase().includes(bad)) {
    rmSync(dist, { recursive: true, force: true });
    throw new Error(`dist/viewer.js contains "${bad}" and could not be inlined`);
  }
}
