// REST side of the instructor view: the live sessions with their figures (instructor token).
export async function fetchSessions(token, { fetchImpl = fetch, base = '' } = {}) {
  const r = await fetchImpl(`${base}/api/sessions`, { headers: { Authorization: `Bearer ${token}` } });
  if (r.status === 401 || r.status === 403) throw new Error('the instructor token was refused');
  if (!r.ok) throw new Error(`listing sessions failed: HTTP ${r.status}`);
  return (await r.json()).filter((s) => s.status !== 'ended');
}

/** Figures of one session row, as the table shows them. */
export function sessionFigures(s) {
  const m = s.metrics ?? {};
  return {
    student: s.student,
    scenario: m.geometry?.scenario_name ?? s.scenario,
    status: s.status,
    rtf: Number.isFinite(m.rtf) ? m.rtf.toFixed(2) : '–',
    molten: Number.isFinite(m.pool_particles) ? String(m.pool_particles) : '–',
  };
}
