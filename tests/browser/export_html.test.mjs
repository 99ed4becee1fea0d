// `octree-graph export-html`: the single file opens from disk, renders the nodes and fills the list
// with no network request; queries and paths are greyed out with the serve hint.
import assert from 'node:assert/strict';
import { readFileSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { after, before, test } from 'node:test';
import { launch, makeScene, runCli, settings, waitReady } from './harness.mjs';

let s;
let browser;
let page;
let html;
let data;
const requests = [];

before(async () => {
  s = settings();
  const scene = makeScene(s, join(s.work, 'scene'), { seed: 2 });
  html = join(s.work, 'scene.html');
  runCli(s.cli, ['export-html', scene.ogx, html, '--cloud', scene.ply, '--max-points', '60000', '-q']);
  const text = readFileSync(html, 'utf8');
  const m = /<script id="og-data" type="application\/json">([\s\S]*?)<\/script>/.exec(text);
  assert.ok(m, 'the file holds the og-data script');
  data = JSON.parse(m[1]);
  browser = await launch(s);
  page = browser.page;
  page.on('request', (r) => requests.push(r.url()));
});

after(async () => {
  if (browser) await browser.close();
});

test('the export is one file: data and script inline', () => {
  const text = readFileSync(html, 'utf8');
  assert.ok(!text.includes('<script src='), 'no external script');
  assert.ok(statSync(html).size > 100000);
  assert.ok(data.graph.nodes.length > 0);
  assert.equal(typeof data.cloud, 'string');
  assert.deepEqual(Object.keys(data.leaves).map(Number).sort((a, b) => a - b), data.graph.nodes.map((n) => n.id).sort((a, b) => a - b));
});

test('it opens from disk with nodes rendered, the list filled and no network request', async () => {
  const url = pathToFileURL(html).href;
  await page.goto(url);
  await waitReady(page);
  assert.equal(await page.evaluate(() => ogViewer.mode()), 'embedded');
  assert.equal(await page.evaluate(() => ogViewer.error()), null);
  const n = data.graph.nodes.length;
  assert.equal(await page.evaluate(() => ogViewer.nodeCount()), n);
  assert.equal(await page.evaluate(() => ogViewer.renderedNodes()), n);
  assert.equal(await page.locator('[data-testid=node-item]').count(), n);
  assert.equal(await page.locator('[data-testid=node-label]').count(), n);
  assert.ok((await page.evaluate(() => ogViewer.nodeLabelsShown())) > 0);
  const cloud = Buffer.from(data.cloud, 'base64');
  assert.equal(await page.evaluate(() => ogViewer.cloudPoints()), cloud.readUInt32LE(0));
  assert.ok(cloud.readUInt32LE(0) > 1000 && cloud.readUInt32LE(0) <= 60000);

  // Leaves come from the file too.
  await page.check('[data-testid=layer-leaves]');
  const leaves = Object.values(data.leaves).reduce((sum, boxes) => sum + boxes.length / 6, 0);
  await page.waitForFunction((count) => ogViewer.leafBoxes() === count, leaves);

  // Selecting from the list works offline.
  const item = page.locator('[data-testid=node-item]').nth(1);
  const id = Number(await item.getAttribute('data-id'));
  await item.click();
  assert.equal(await page.evaluate(() => ogViewer.highlighted()), id);

  // Queries and paths are off, with the hint.
  for (const testid of ['query-input', 'query-submit', 'path-pick', 'plan-go']) {
    assert.equal(await page.locator(`[data-testid=${testid}]`).isDisabled(), true, testid);
  }
  assert.equal(await page.locator('[data-testid=embedded-hint]').isVisible(), true);
  assert.match(await page.locator('[data-testid=embedded-hint]').innerText(), /queries and paths need octree-graph serve/);
  await page.screenshot({ path: join(s.work, 'export-html.png') });

  assert.deepEqual(requests.filter((r) => r !== url && !r.startsWith('data:')), []);
  assert.deepEqual(browser.problems, []);
});
