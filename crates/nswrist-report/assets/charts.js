"use strict";
// Charts on a canvas: time plots linked to the animation (a cursor, click to seek, hover
// read-out) and the validation's histograms, log-log bands and grids (hover read-out).
const Charts = (() => {
  const M = { left: 64, right: 12, top: 22, bottom: 30 };

  function fmt(x) {
    if (x === null || x === undefined || !Number.isFinite(x)) return "–";
    if (x === 0) return "0";
    const a = Math.abs(x);
    if (a >= 1e4 || a < 1e-3) return x.toExponential(3);
    return Number(x.toPrecision(4)).toString();
  }

  // "Nice" ticks over [lo, hi].
  function ticks(lo, hi, n) {
    const span = hi - lo;
    if (!(span > 0)) return [lo];
    const raw = span / n;
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => span / s <= n) || 10 * mag;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) out.push(Math.abs(v) < 1e-12 * span ? 0 : v);
    return out;
  }

  // Ticks of a log axis over [lo, hi] (log10 values): 1, 2, 5 × 10^k, or only the
  // powers of ten when those are too many; returned as log10 values.
  function logTicks(lo, hi, n) {
    const out = [];
    for (const ms of [[1, 2, 5], [1]]) {
      out.length = 0;
      for (let k = Math.floor(lo) - 1; k <= Math.ceil(hi); k++) {
        for (const m of ms) {
          const v = Math.log10(m) + k;
          if (v >= lo - 1e-9 && v <= hi + 1e-9) out.push(v);
        }
      }
      if (out.length <= n) break;
    }
    return out.length >= 2 ? out : ticks(lo, hi, n);
  }

  function makeCanvas(parent, height) {
    const wrap = document.createElement("div");
    wrap.className = "chart";
    const canvas = document.createElement("canvas");
    const tip = document.createElement("div");
    tip.className = "tip";
    wrap.append(canvas, tip);
    parent.append(wrap);
    const w = Math.max(320, Math.floor(wrap.clientWidth || parent.clientWidth || 600));
    canvas.width = w;
    canvas.height = height;
    canvas.style.width = w + "px";
    canvas.style.height = height + "px";
    return { wrap, canvas, tip };
  }

  function axes(ctx, w, h, xr, yr, xl, yl, xlog, ylog) {
    const X = (x) => M.left + ((xlog ? Math.log10(x) : x) - xr[0]) / (xr[1] - xr[0]) * (w - M.left - M.right);
    const Y = (y) => h - M.bottom - ((ylog ? Math.log10(y) : y) - yr[0]) / (yr[1] - yr[0]) * (h - M.top - M.bottom);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, w, h);
    ctx.strokeStyle = "#d1d5db";
    ctx.lineWidth = 1;
    ctx.font = "11px sans-serif";
    ctx.fillStyle = "#374151";
    for (const v of ylog ? logTicks(yr[0], yr[1], 5) : ticks(yr[0], yr[1], 4)) {
      const y = h - M.bottom - (v - yr[0]) / (yr[1] - yr[0]) * (h - M.top - M.bottom);
      ctx.beginPath(); ctx.moveTo(M.left, y); ctx.lineTo(w - M.right, y); ctx.stroke();
      ctx.textAlign = "right";
      ctx.fillText(ylog ? fmt(Math.pow(10, v)) : fmt(v), M.left - 4, y + 4);
    }
    for (const v of xlog ? logTicks(xr[0], xr[1], 8) : ticks(xr[0], xr[1], 8)) {
      const x = M.left + (v - xr[0]) / (xr[1] - xr[0]) * (w - M.left - M.right);
      ctx.beginPath(); ctx.moveTo(x, M.top); ctx.lineTo(x, h - M.bottom); ctx.stroke();
      ctx.textAlign = "center";
      ctx.fillText(xlog ? fmt(Math.pow(10, v)) : fmt(v), x, h - M.bottom + 14);
    }
    ctx.strokeStyle = "#6b7280";
    ctx.strokeRect(M.left, M.top, w - M.left - M.right, h - M.top - M.bottom);
    ctx.textAlign = "left";
    ctx.fillStyle = "#111827";
    ctx.fillText(yl, 4, 13);
    ctx.textAlign = "right";
    ctx.fillText(xl, w - M.right, h - 3);
    ctx.textAlign = "left";
    return { X, Y };
  }

  function range(values, pad) {
    let lo = Infinity, hi = -Infinity;
    for (const v of values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!(lo <= hi)) return [0, 1];
    if (hi - lo < 1e-12 * Math.max(1, Math.abs(hi))) { lo -= 0.5 * Math.max(1e-9, Math.abs(lo)); hi += 0.5 * Math.max(1e-9, Math.abs(hi)); }
    const p = pad * (hi - lo);
    return [lo - p, hi + p];
  }

  function showTip(tip, x, y, html, wrapWidth) {
    tip.innerHTML = html;
    tip.style.display = "block";
    const left = x + 14 + 220 > wrapWidth ? x - 230 : x + 14;
    tip.style.left = left + "px";
    tip.style.top = Math.max(0, y - 10) + "px";
  }

  // A time plot: series as lines (mean per column, with the column's min..max as a
  // vertical stroke so that no sample is hidden) or bands; stage starts dashed.
  class TimePlot {
    constructor(parent, plot, tRange, stages, onSeek) {
      const title = document.createElement("h3");
      title.textContent = plot.title;
      parent.append(title);
      const legend = document.createElement("div");
      legend.className = "legend";
      for (const s of plot.series) {
        const item = document.createElement("span");
        item.innerHTML = `<i style="background:${s.color}"></i>`;
        item.append(document.createTextNode(s.name + (s.band ? " (min/max band, mean)" : "")));
        legend.append(item);
      }
      parent.append(legend);
      const { wrap, canvas, tip } = makeCanvas(parent, 170);
      this.plot = plot; this.canvas = canvas; this.tip = tip; this.wrap = wrap;
      this.tRange = tRange; this.stages = stages;
      const all = [];
      for (const s of plot.series) all.push(...s.min, ...s.max);
      for (const l of plot.levels) all.push(l.y);
      this.yRange = range(all, 0.06);
      this.background = document.createElement("canvas");
      this.background.width = canvas.width; this.background.height = canvas.height;
      this.paint(this.background.getContext("2d"));
      this.cursor = tRange[0];
      canvas.addEventListener("click", (e) => {
        const t = this.timeAt(e.offsetX);
        if (t !== null) onSeek(t);
      });
      canvas.addEventListener("mousemove", (e) => this.hover(e.offsetX, e.offsetY));
      canvas.addEventListener("mouseleave", () => { tip.style.display = "none"; });
      this.draw(tRange[0]);
    }
    timeAt(px) {
      const w = this.canvas.width;
      const f = (px - M.left) / (w - M.left - M.right);
      if (f < 0 || f > 1) return null;
      return this.tRange[0] + f * (this.tRange[1] - this.tRange[0]);
    }
    paint(ctx) {
      const w = this.canvas.width, h = this.canvas.height, p = this.plot;
      const { X, Y } = axes(ctx, w, h, this.tRange, this.yRange, "t [s]", p.y_label);
      this.X = X; this.Y = Y;
      ctx.save();
      ctx.beginPath(); ctx.rect(M.left, M.top, w - M.left - M.right, h - M.top - M.bottom); ctx.clip();
      let lastLabel = -Infinity;
      for (const st of this.stages) {
        const x = X(st.t);
        ctx.strokeStyle = "#9ca3af"; ctx.setLineDash([4, 3]);
        ctx.beginPath(); ctx.moveTo(x, M.top); ctx.lineTo(x, h - M.bottom); ctx.stroke();
        ctx.setLineDash([]);
        if (x - lastLabel > 22) {
          ctx.fillStyle = "#6b7280"; ctx.fillText(`S${st.stage}`, x + 3, M.top + 11);
          lastLabel = x;
        }
      }
      for (const l of p.levels) {
        const y = Y(l.y);
        ctx.strokeStyle = "#b45309"; ctx.setLineDash([6, 3]);
        ctx.beginPath(); ctx.moveTo(M.left, y); ctx.lineTo(w - M.right, y); ctx.stroke();
        ctx.setLineDash([]);
        ctx.fillStyle = "#b45309"; ctx.fillText(l.label, M.left + 4, y - 3);
      }
      for (const s of p.series) {
        const n = s.t.length;
        if (s.band) {
          ctx.fillStyle = s.color; ctx.globalAlpha = 0.3;
          ctx.beginPath();
          for (let i = 0; i < n; i++) { const x = X(s.t[i]), y = Y(s.max[i]); i ? ctx.lineTo(x, y) : ctx.moveTo(x, y); }
          for (let i = n - 1; i >= 0; i--) ctx.lineTo(X(s.t[i]), Y(s.min[i]));
          ctx.closePath(); ctx.fill(); ctx.globalAlpha = 1;
        } else {
          ctx.strokeStyle = s.color; ctx.lineWidth = 1;
          ctx.beginPath();
          for (let i = 0; i < n; i++) {
            if (!Number.isFinite(s.min[i])) continue;
            const x = X(s.t[i]);
            ctx.moveTo(x, Y(s.min[i])); ctx.lineTo(x, Y(s.max[i]) - 0.01);
          }
          ctx.stroke();
        }
        ctx.strokeStyle = s.color; ctx.lineWidth = 1.6;
        ctx.beginPath();
        let pen = false;
        for (let i = 0; i < n; i++) {
          if (!Number.isFinite(s.mean[i])) { pen = false; continue; }
          const x = X(s.t[i]), y = Y(s.mean[i]);
          pen ? ctx.lineTo(x, y) : ctx.moveTo(x, y);
          pen = true;
        }
        ctx.stroke();
      }
      ctx.restore();
    }
    draw(t) {
      this.cursor = t;
      const ctx = this.canvas.getContext("2d");
      ctx.drawImage(this.background, 0, 0);
      const x = this.X(t);
      ctx.strokeStyle = "#dc2626"; ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.moveTo(x, M.top); ctx.lineTo(x, this.canvas.height - M.bottom); ctx.stroke();
    }
    // The values of every series at the column nearest the pointer.
    hover(px, py) {
      const t = this.timeAt(px);
      if (t === null) { this.tip.style.display = "none"; return; }
      const rows = [`t = ${fmt(t)} s`];
      for (const s of this.plot.series) {
        const i = nearest(s.t, t);
        if (i < 0) continue;
        const v = s.band || s.min[i] !== s.max[i]
          ? `${fmt(s.mean[i])} (${fmt(s.min[i])} … ${fmt(s.max[i])})`
          : fmt(s.mean[i]);
        rows.push(`${s.name}: ${v}`);
      }
      showTip(this.tip, px, py, rows.join("<br>"), this.canvas.width);
    }
  }

  // Index of the value of sorted `ts` nearest t (−1 when empty).
  function nearest(ts, t) {
    if (!ts.length) return -1;
    let lo = 0, hi = ts.length - 1;
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (ts[mid] <= t) lo = mid; else hi = mid; }
    return Math.abs(ts[hi] - t) < Math.abs(ts[lo] - t) ? hi : lo;
  }

  const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];

  // One validation figure with a hover read-out.
  function validationChart(parent, chart) {
    const title = document.createElement("h3");
    title.textContent = `${chart.title} (${chart.file})`;
    parent.append(title);
    const { canvas, tip } = makeCanvas(parent, 260);
    const ctx = canvas.getContext("2d");
    const w = canvas.width, h = canvas.height;
    let hit = () => null; // (px, py) -> html or null
    if (chart.kind === "histogram") {
      const lo = Math.min(...chart.series.map((s) => s.lo)), hi = Math.max(...chart.series.map((s) => s.hi));
      const top = Math.max(1, ...chart.series.flatMap((s) => s.bins));
      const { X, Y } = axes(ctx, w, h, [lo, hi], [0, top * 1.08], chart.x_label, chart.y_label || "trials");
      chart.series.forEach((s, k) => {
        const dw = (s.hi - s.lo) / s.bins.length;
        ctx.strokeStyle = COLORS[k % COLORS.length]; ctx.fillStyle = COLORS[k % COLORS.length]; ctx.lineWidth = 1.8;
        ctx.globalAlpha = 0.18;
        s.bins.forEach((c, i) => ctx.fillRect(X(s.lo + i * dw), Y(c), X(s.lo + (i + 1) * dw) - X(s.lo + i * dw), Y(0) - Y(c)));
        ctx.globalAlpha = 1;
        ctx.beginPath(); ctx.moveTo(X(s.lo), Y(0));
        s.bins.forEach((c, i) => { ctx.lineTo(X(s.lo + i * dw), Y(c)); ctx.lineTo(X(s.lo + (i + 1) * dw), Y(c)); });
        ctx.lineTo(X(s.hi), Y(0)); ctx.stroke();
      });
      legend(ctx, w, chart.series.map((s) => s.label));
      hit = (px) => {
        const x = lo + (px - M.left) / (w - M.left - M.right) * (hi - lo);
        const rows = [];
        for (const s of chart.series) {
          const dw = (s.hi - s.lo) / s.bins.length;
          const i = Math.floor((x - s.lo) / dw);
          if (i >= 0 && i < s.bins.length) rows.push(`${s.label}: [${fmt(s.lo + i * dw)}, ${fmt(s.lo + (i + 1) * dw)}) → ${s.bins[i]} trials`);
        }
        return rows.length ? rows.join("<br>") : null;
      };
    } else if (chart.kind === "loglog") {
      const pts = chart.series.flatMap((s) => s.points).filter((p) => p[0] > 0 && p[2] > 0);
      const xr = range(pts.map((p) => Math.log10(p[0])), 0.05);
      const yr = range(pts.flatMap((p) => [Math.log10(p[2]), Math.log10(p[3])]), 0.08);
      const { X, Y } = axes(ctx, w, h, xr, yr, chart.x_label, chart.y_label, true, true);
      const marks = [];
      chart.series.forEach((s, k) => {
        ctx.strokeStyle = COLORS[k % COLORS.length]; ctx.fillStyle = COLORS[k % COLORS.length]; ctx.lineWidth = 1.5;
        const good = s.points.filter((p) => p[0] > 0 && p[1] > 0 && p[2] > 0);
        ctx.beginPath();
        good.forEach((p, i) => (i ? ctx.lineTo(X(p[0]), Y(p[1])) : ctx.moveTo(X(p[0]), Y(p[1]))));
        ctx.stroke();
        for (const p of good) {
          ctx.beginPath(); ctx.moveTo(X(p[0]), Y(p[2])); ctx.lineTo(X(p[0]), Y(p[3])); ctx.stroke();
          ctx.beginPath(); ctx.arc(X(p[0]), Y(p[1]), 3.5, 0, 2 * Math.PI); ctx.fill();
          marks.push({ x: X(p[0]), y: Y(p[1]), html: `${s.label}<br>x = ${fmt(p[0])}<br>mid ${fmt(p[1])}, range ${fmt(p[2])} … ${fmt(p[3])}` });
        }
        const last = good[good.length - 1];
        if (last && Number.isFinite(s.order)) {
          // The reference slope x^order through the last point.
          ctx.setLineDash([5, 4]);
          ctx.beginPath();
          const x0 = Math.pow(10, xr[0]);
          ctx.moveTo(X(x0), Y(last[1] * Math.pow(x0 / last[0], s.order)));
          ctx.lineTo(X(last[0]), Y(last[1]));
          ctx.stroke(); ctx.setLineDash([]);
        }
      });
      legend(ctx, w, chart.series.map((s) => s.label));
      hit = (px, py) => {
        let best = null, bd = 400;
        for (const m of marks) { const d = (m.x - px) ** 2 + (m.y - py) ** 2; if (d < bd) { bd = d; best = m; } }
        return best ? best.html : null;
      };
    } else {
      const s = chart.series[0] || { cells: [], dx: 1, dy: 1 };
      const xs = s.cells.map((c) => c[0]), ys = s.cells.map((c) => c[1]);
      const xr = [Math.min(...xs) - s.dx / 2, Math.max(...xs) + s.dx / 2];
      const yr = [Math.min(...ys) - s.dy / 2, Math.max(...ys) + s.dy / 2];
      const { X, Y } = axes(ctx, w, h, xr, yr, chart.x_label, chart.y_label);
      const vals = s.cells.map((c) => c[2]).filter((v) => typeof v === "number");
      const vr = range(vals, 0);
      for (const [x, y, v] of s.cells) {
        ctx.fillStyle = v === "failed" ? "#dc2626" : v === "infeasible" ? "#e5e7eb"
          : `hsl(${(210 - 170 * (v - vr[0]) / (vr[1] - vr[0] || 1)).toFixed(1)},70%,50%)`;
        ctx.fillRect(X(x - s.dx / 2), Y(y + s.dy / 2), X(x + s.dx / 2) - X(x - s.dx / 2) - 1, Y(y - s.dy / 2) - Y(y + s.dy / 2) - 1);
      }
      parent.append(Object.assign(document.createElement("p"), {
        className: "note",
        textContent: `colour: ${fmt(vr[0])} (blue) … ${fmt(vr[1])} (orange); grey: infeasible; red: failed`,
      }));
      hit = (px, py) => {
        for (const [x, y, v] of s.cells) {
          if (px >= X(x - s.dx / 2) && px < X(x + s.dx / 2) && py >= Y(y + s.dy / 2) && py < Y(y - s.dy / 2)) {
            return `x = ${fmt(x)}, y = ${fmt(y)}<br>${typeof v === "number" ? fmt(v) : v}`;
          }
        }
        return null;
      };
    }
    canvas.addEventListener("mousemove", (e) => {
      const html = hit(e.offsetX, e.offsetY);
      if (html) showTip(tip, e.offsetX, e.offsetY, html, w); else tip.style.display = "none";
    });
    canvas.addEventListener("mouseleave", () => { tip.style.display = "none"; });
    return canvas;
  }

  function legend(ctx, w, labels) {
    ctx.font = "11px sans-serif";
    labels.forEach((l, k) => {
      const y = M.top + 14 + 14 * k;
      ctx.fillStyle = COLORS[k % COLORS.length];
      ctx.fillRect(w - M.right - 170, y - 8, 10, 10);
      ctx.fillStyle = "#111827";
      ctx.fillText(l, w - M.right - 155, y);
    });
  }

  return { TimePlot, validationChart, fmt, nearest };
})();
