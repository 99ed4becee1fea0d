// Turns a query plan ({target, relation, anchors: [str | plan]}) into readable steps.

// "largest chair" for {target: "chair", size: "largest"}.
function noun(p) {
  const target = String(p.target ?? '?');
  return typeof p.size === 'string' ? `${p.size} ${target}` : target;
}

function phrase(p) {
  if (typeof p === 'string') return p;
  if (!p || typeof p !== 'object') return String(p);
  const anchors = Array.isArray(p.anchors) ? p.anchors : [];
  if (!p.relation || anchors.length === 0) return noun(p);
  return `${noun(p)} ${p.relation} ${anchors.map(phrase).join(' and ')}`;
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
    const anchors = Array.isArray(p.anchors) ? p.anchors : [];
    anchors.forEach(visit);
    if (p.relation && anchors.length) {
      steps.push({ find: noun(p), relation: p.relation, anchors: anchors.map(phrase) });
    } else {
      steps.push({ find: noun(p) });
    }
  };
  visit(plan);
  return steps;
}
