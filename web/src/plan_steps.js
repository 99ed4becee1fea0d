// Turns a query plan ({target, relation, anchors: [str | plan], and: [{relation, anchors}]})
// into readable steps.

// "largest chair" for {target: "chair", size: "largest"}.
function noun(p) {
  const target = String(p.target ?? '?');
  return typeof p.size === 'string' ? `${p.size} ${target}` : target;
}

// The relations to the room itself, which take no anchors: how a step names them.
const ROOM = { corner: 'in a corner of', middle: 'in the middle of' };

// One relation as {relation, anchors}, or null; a room relation reads "in a corner of" the room.
function relation(name, anchors) {
  if (!name) return null;
  if (Object.hasOwn(ROOM, name)) return { relation: ROOM[name], anchors: ['the room'], room: true };
  return Array.isArray(anchors) && anchors.length ? { relation: name, anchors } : null;
}

// The plan's relations: its own, then its "and" conditions, each {relation, anchors}.
function relations(p) {
  const out = [];
  const own = relation(p.relation, p.anchors);
  if (own) out.push(own);
  for (const c of Array.isArray(p.and) ? p.and : []) {
    const more = c && typeof c === 'object' ? relation(c.relation, c.anchors) : null;
    if (more) out.push(more);
  }
  return out;
}

function phrase(p) {
  if (typeof p === 'string') return p;
  if (!p || typeof p !== 'object') return String(p);
  const rels = relations(p);
  if (rels.length === 0) return noun(p);
  return `${noun(p)} ${rels.map((r) => `${r.relation} ${r.anchors.map(phrase).join(' and ')}`).join(', ')}`;
}

/** Steps in evaluation order: anchors first, the target last. Each step: {html-free text parts}. */
export function planSteps(plan) {
  if (plan && typeof plan === 'object' && plan.plan && typeof plan.plan === 'object') plan = plan.plan;
  if (plan && Array.isArray(plan.steps)) {
    return plan.steps.map((s) => (typeof s === 'string' ? { text: s } : { text: JSON.stringify(s) }));
  }
  if (typeof plan === 'string') return [{ find: plan }];
  if (!plan || typeof plan !== 'object' || plan.target === undefined) return [];
  const steps = [];
  const visit = (p) => {
    if (typeof p === 'string') {
      steps.push({ find: p });
      return;
    }
    const rels = relations(p);
    for (const r of rels) if (!r.room) r.anchors.forEach(visit);
    for (const r of rels) steps.push({ find: noun(p), relation: r.relation, anchors: r.anchors.map(phrase) });
    if (rels.length === 0) steps.push({ find: noun(p) });
  };
  visit(plan);
  return steps;
}
