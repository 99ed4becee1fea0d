// Turns a query plan ({target, relation, anchors: [str | plan], and: [{relation, anchors}]})
// into readable steps.

// "largest chair" for {target: "chair", size: "largest"}.
function noun(p) {
  const target = String(p.target ?? '?');
  return typeof p.size === 'string' ? `${p.size} ${target}` : target;
}

// The plan's relations: its own, then its "and" conditions, each {relation, anchors}.
function relations(p) {
  const out = [];
  const anchors = Array.isArray(p.anchors) ? p.anchors : [];
  if (p.relation && anchors.length) out.push({ relation: p.relation, anchors });
  for (const c of Array.isArray(p.and) ? p.and : []) {
    if (c && typeof c === 'object' && c.relation && Array.isArray(c.anchors) && c.anchors.length)
      out.push({ relation: c.relation, anchors: c.anchors });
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
    for (const r of rels) r.anchors.forEach(visit);
    for (const r of rels) steps.push({ find: noun(p), relation: r.relation, anchors: r.anchors.map(phrase) });
    if (rels.length === 0) steps.push({ find: noun(p) });
  };
  visit(plan);
  return steps;
}
