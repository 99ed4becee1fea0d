// The viewer's plan steps (web/src/plan_steps.js): anchors first, then one step per relation of
// the target, its "and" conditions included. Plain node, no browser.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
const { planSteps } = await import(path.join(here, '../../web/src/plan_steps.js'));

test('a bare target is one find step', () => {
  assert.deepEqual(planSteps({ target: 'chair', size: 'largest' }), [{ find: 'largest chair' }]);
  assert.deepEqual(planSteps('sofa'), [{ find: 'sofa' }]);
});

test('a chain finds its anchors first', () => {
  const plan = { target: 'lamp', relation: 'on',
                 anchors: [{ target: 'nightstand', relation: 'closest', anchors: ['bed'] }] };
  assert.deepEqual(planSteps(plan), [
    { find: 'bed' },
    { find: 'nightstand', relation: 'closest', anchors: ['bed'] },
    { find: 'lamp', relation: 'on', anchors: ['nightstand closest bed'] },
  ]);
});

test('each "and" condition is a step of its own, after every anchor', () => {
  const plan = { target: 'chair', relation: 'near', anchors: ['desk'],
                 and: [{ relation: 'closest', anchors: [{ target: 'window', relation: 'near',
                                                          anchors: ['door'] }] },
                       { relation: 'between', anchors: ['bed', 'tv'] }] };
  assert.deepEqual(planSteps(plan), [
    { find: 'desk' },
    { find: 'door' },
    { find: 'window', relation: 'near', anchors: ['door'] },
    { find: 'bed' },
    { find: 'tv' },
    { find: 'chair', relation: 'near', anchors: ['desk'] },
    { find: 'chair', relation: 'closest', anchors: ['window near door'] },
    { find: 'chair', relation: 'between', anchors: ['bed', 'tv'] },
  ]);
  const nested = { target: 'lamp', relation: 'on', anchors: [plan] };
  assert.equal(planSteps(nested).at(-1).anchors[0],
               'chair near desk, closest window near door, between bed and tv');
});

test('corner and middle are places in the room, with no anchor to find', () => {
  const plan = { target: 'chair', relation: 'corner', and: [{ relation: 'near', anchors: ['window'] }] };
  assert.deepEqual(planSteps(plan), [
    { find: 'window' },
    { find: 'chair', relation: 'in a corner of', anchors: ['the room'] },
    { find: 'chair', relation: 'near', anchors: ['window'] },
  ]);
  const lamp = { target: 'lamp', relation: 'on', anchors: [{ target: 'table', relation: 'middle' }] };
  assert.deepEqual(planSteps(lamp), [
    { find: 'table', relation: 'in the middle of', anchors: ['the room'] },
    { find: 'lamp', relation: 'on', anchors: ['table in the middle of the room'] },
  ]);
});

test('explanation steps are shown as they are', () => {
  assert.deepEqual(planSteps({ steps: ['a', { k: 1 }] }), [{ text: 'a' }, { text: '{"k":1}' }]);
  assert.deepEqual(planSteps({ plan: { target: 'x' } }), [{ find: 'x' }]);
});
