// A small drawing of each robot, from its state vector. Lengths come from the run's meta.
const INK = '#1d2330', LINK = '#4a6fa5', JOINT = '#f4f6fa', AIR = '#6cb4e4', REF = '#d62728';

function joint(ctx, x, y, r = 6) {
  ctx.fillStyle = JOINT; ctx.strokeStyle = INK; ctx.lineWidth = 2;
  ctx.beginPath(); ctx.arc(x, y, r, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
}

function link(ctx, x0, y0, x1, y1, w = 10, color = LINK) {
  ctx.strokeStyle = color; ctx.lineWidth = w; ctx.lineCap = 'round';
  ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
}

function ghost(ctx, pts) {
  ctx.save(); ctx.setLineDash([5, 4]); ctx.strokeStyle = REF; ctx.lineWidth = 1.5;
  ctx.beginPath(); ctx.moveTo(pts[0][0], pts[0][1]);
  for (const p of pts.slice(1)) ctx.lineTo(p[0], p[1]);
  ctx.stroke(); ctx.restore();
}

// Planar chain from (ox, oy): absolute angles measured by `dir(θ)` → screen direction.
function chain(ox, oy, lengths, absAngles, scale, dir) {
  const pts = [[ox, oy]];
  let x = ox, y = oy;
  lengths.forEach((l, i) => {
    const [dx, dy] = dir(absAngles[i]);
    x += dx * l * scale; y += dy * l * scale;
    pts.push([x, y]);
  });
  return pts;
}

function label(ctx, text, x, y) {
  ctx.fillStyle = '#5b6475'; ctx.font = '12px system-ui, sans-serif'; ctx.fillText(text, x, y);
}

// Every robot picture is laid out on 320 × 260 units; its backing store holds the screen's
// pixel ratio times the canvas's CSS size (at least 320 px wide: the cards show it smaller),
// so lines and text stay sharp on a 2× or 3× screen and the readout at least 12 CSS px.
const W = 320, H = 260;
export function sizeRobot(canvas, dpr = window.devicePixelRatio || 1) {
  const css = Math.max(W, canvas.clientWidth || W);
  canvas.width = Math.round(css * dpr);
  canvas.height = Math.round((css * H * dpr) / W);
}

// `labels: false` leaves out the angle readout (the Start-here cards' small pictures).
export function drawRobot(canvas, meta, state, reference, { labels = true } = {}) {
  const say = labels ? label : () => {};
  const ctx = canvas.getContext('2d');
  const k = canvas.width / W;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.setTransform(k, 0, 0, k, 0, 0);
  if (!meta || !state) return;
  const L = meta.link_lengths;
  const deg = (r) => (r * 180 / Math.PI).toFixed(1) + '°';
  switch (meta.plant) {
    case 'triple-pendulum': {
      const s = (H - 40) / (L[0] + L[1] + L[2]);
      const up = (a) => [Math.sin(a), -Math.cos(a)];
      if (reference) ghost(ctx, chain(W / 2, H - 20, L, reference, s, up));
      const p = chain(W / 2, H - 20, L, [state[0], state[1], state[2]], s, up);
      ctx.fillStyle = '#c9ced8'; ctx.fillRect(W / 2 - 40, H - 16, 80, 8);
      for (let i = 0; i < 3; i++) link(ctx, p[i][0], p[i][1], p[i + 1][0], p[i + 1][1], 9 - i);
      p.slice(0, 3).forEach(([x, y]) => joint(ctx, x, y, 5));
      say(ctx, `θ = ${deg(state[0])}, ${deg(state[1])}, ${deg(state[2])}`, 8, 16);
      break;
    }
    case 'scara':
    case 'direct-drive': {
      // Seen from above: angles from the x axis, counter-clockwise.
      const s = (Math.min(W, H) / 2 - 16) / (L[0] + L[1]);
      const ox = meta.plant === 'scara' ? 40 : W / 2, oy = meta.plant === 'scara' ? H - 30 : H / 2;
      const dir = (a) => [Math.cos(a), -Math.sin(a)];
      const sc = meta.plant === 'scara' ? s * 1.6 : s;
      if (reference) ghost(ctx, chain(ox, oy, L, [reference[0], reference[0] + reference[1]], sc, dir));
      const p = chain(ox, oy, L, [state[0], state[0] + state[1]], sc, dir);
      link(ctx, p[0][0], p[0][1], p[1][0], p[1][1], 12);
      link(ctx, p[1][0], p[1][1], p[2][0], p[2][1], 8);
      joint(ctx, p[0][0], p[0][1], 8); joint(ctx, p[1][0], p[1][1]);
      ctx.fillStyle = INK; ctx.beginPath(); ctx.arc(p[2][0], p[2][1], 3, 0, 2 * Math.PI); ctx.fill();
      say(ctx, `q = ${deg(state[0])}, ${deg(state[1])}` + (meta.plant === 'scara' ? '  (top view)' : ''), 8, 16);
      break;
    }
    case 'soft-arm': {
      // Vertical plane, hanging down from the shoulder; bladders as ellipses at each joint.
      const s = (H - 50) / (L[0] + L[1]);
      const down = (a) => [Math.sin(a), Math.cos(a)];
      const ox = W / 2, oy = 24;
      if (reference) ghost(ctx, chain(ox, oy, L, [reference[0], reference[0] + reference[1]], s, down));
      const p = chain(ox, oy, L, [state[0], state[0] + state[1]], s, down);
      bladders(ctx, p[0][0], p[0][1], state[0], state[4], state[5], 'down');
      bladders(ctx, p[1][0], p[1][1], state[0] + state[1], state[6], state[7], 'down');
      link(ctx, p[0][0], p[0][1], p[1][0], p[1][1], 14, '#8fa8c8');
      link(ctx, p[1][0], p[1][1], p[2][0], p[2][1], 11, '#8fa8c8');
      joint(ctx, p[0][0], p[0][1]); joint(ctx, p[1][0], p[1][1]);
      say(ctx, `q = ${deg(state[0])}, ${deg(state[1])}`, 8, 16);
      break;
    }
    case 'soft-joint': {
      const ox = W / 2, oy = H - 50, l = Math.min(H - 80, W / 2 - 30);
      const up = (a) => [Math.sin(a), -Math.cos(a)];
      if (reference) ghost(ctx, chain(ox, oy, [1], [reference[0]], l, up));
      bladders(ctx, ox, oy, state[0], state[2], state[3], 'up');
      const p = chain(ox, oy, [1], [state[0]], l, up);
      link(ctx, ox, oy, p[1][0], p[1][1], 16, '#8fa8c8');
      joint(ctx, ox, oy, 7);
      say(ctx, `θ = ${deg(state[0])}   P0 = ${state[2].toFixed(1)}  P1 = ${state[3].toFixed(1)} psi`, 8, 16);
      break;
    }
    default: {
      // hybrid-pam: forearm from the elbow, angle from the horizontal; the PAM pulls it up.
      const ox = 70, oy = H / 2 + 20, l = W - 110;
      const dir = (a) => [Math.cos(a), -Math.sin(a)];
      if (reference) ghost(ctx, chain(ox, oy, [1], [reference[0]], l, dir));
      const p = chain(ox, oy, [1], [state[0]], l, dir);
      const P = Math.max(0, state[2]);
      // Muscle from the upper arm anchor to a point on the forearm; thicker with pressure.
      const ax = ox - 10, ay = oy - 90;
      const mx = ox + (p[1][0] - ox) * 0.2, my = oy + (p[1][1] - oy) * 0.2;
      ctx.strokeStyle = P > 0.05 ? AIR : '#c9ced8'; ctx.lineWidth = 6 + 30 * P; ctx.lineCap = 'round';
      ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(mx, my); ctx.stroke();
      link(ctx, ox, oy, ox - 10, oy - 110, 12, '#c9ced8');
      link(ctx, ox, oy, p[1][0], p[1][1], 12);
      joint(ctx, ox, oy, 8);
      say(ctx, `θ = ${deg(state[0])}   P = ${(state[2]).toFixed(3)} MPa`, 8, 16);
    }
  }
}

function bladders(ctx, x, y, angle, p0, p1, way) {
  // Two bladders either side of the joint, sized by pressure (0–25 psi).
  const n = way === 'up' ? [Math.cos(angle), Math.sin(angle)] : [Math.cos(angle), -Math.sin(angle)];
  [[p0, 1], [p1, -1]].forEach(([p, side]) => {
    const r = 6 + 0.9 * Math.max(0, p);
    ctx.fillStyle = `rgba(108, 180, 228, ${0.25 + 0.03 * Math.max(0, p)})`;
    ctx.strokeStyle = '#3a87bd'; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.ellipse(x + side * n[0] * 18, y + side * n[1] * 18, r, r * 0.7, angle, 0, 2 * Math.PI);
    ctx.fill(); ctx.stroke();
  });
}
