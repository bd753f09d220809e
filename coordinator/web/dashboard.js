// The MuRAL Cluster dashboard (docs/monitoring.md#the-dashboard): a job list and a page per
// job, drawn from the coordinator's JSON API (/api/v1/...), polled once a second. Plain
// DOM code, no framework; every text from the API goes in with textContent, never as HTML.
"use strict";

const PHASES = [
  ["PHASE_TRAIN", "train"],
  ["PHASE_RETRIEVAL", "retrieval"],
  ["PHASE_SEARCH", "search"],
  ["PHASE_RL", "rl"],
];
const PHASE_NAME = Object.fromEntries(PHASES);
const TERMINAL = new Set(["done", "failed", "cancelled"]);
// The colours of curves.svg (experiment/report.cc), one per opponent count.
const COLOURS = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e"];
const POLL_MS = 1000;

let session = null;  // {role, csrf}
let timer = null;
let generation = 0;  // a view's polls stop when another view starts

// ---- helpers ----

// el("td", {class: "num"}, "text", childElement, ...)
function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    e.setAttribute(k, v === true ? "" : String(v));
  }
  for (const c of children.flat()) {
    if (c === undefined || c === null) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

function svg(tag, attrs, ...children) {
  const e = document.createElementNS("http://www.w3.org/2000/svg", tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, String(v));
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

const stateName = (s) => String(s || "").replace("JOB_STATE_", "").toLowerCase();
const num = (x) => Number(x || 0);  // int64 fields arrive as strings in protobuf's JSON
const rate = (successes, done) => (done > 0 ? successes / done : null);
const fmtRate = (r) => (r === null || r === undefined ? "–" : r.toFixed(3));

function fmtDuration(seconds) {
  if (!seconds || seconds <= 0) return "–";
  const s = Math.round(seconds);
  if (s < 60) return `${s} s`;
  if (s < 3600) return `${Math.floor(s / 60)} min ${s % 60} s`;
  return `${Math.floor(s / 3600)} h ${Math.floor((s % 3600) / 60)} min`;
}

function bar(done, total) {
  const b = el("span", {class: "bar"}, el("span"));
  b.firstChild.style.width = `${total > 0 ? (100 * done) / total : 0}%`;
  return b;
}

class ApiError extends Error {}

async function api(path, options) {
  const r = await fetch(path, Object.assign({credentials: "same-origin"}, options || {}));
  if (r.status === 401) {
    window.location.assign("/login");
    throw new ApiError("not logged in");
  }
  const body = await r.json();
  if (!r.ok) throw new ApiError((body.error && body.error.message) || `HTTP ${r.status}`);
  return body;
}

function post(path) {
  return api(path, {method: "POST", headers: {"X-CSRF-Token": (session && session.csrf) || ""}});
}

function replace(id, node) {
  const old = document.getElementById(id);
  if (old) old.replaceWith(node);
}

function stamp() {
  document.getElementById("updated").textContent = `updated ${new Date().toLocaleTimeString()}`;
}

function showError(e) {
  const main = document.getElementById("main");
  const p = document.getElementById("api-error") || main.insertBefore(el("p", {id: "api-error", class: "error"}), main.firstChild);
  p.textContent = e ? `The coordinator did not answer: ${e.message}` : "";
}

// Runs `refresh` now and then every POLL_MS until it returns false or the view changes.
function poll(refresh) {
  const mine = ++generation;
  clearTimeout(timer);
  const tick = async () => {
    if (mine !== generation) return;
    let again = true;
    try {
      again = await refresh();
      showError(null);
      stamp();
    } catch (e) {
      if (!(e instanceof ApiError && e.message === "not logged in")) showError(e);
    }
    if (again !== false && mine === generation) timer = setTimeout(tick, POLL_MS);
  };
  tick();
}

// ---- the job list ----

function phaseCells(job) {
  const list = el("div", {class: "phase-list"});
  for (const p of job.progress || []) {
    list.append(el("span", {}, PHASE_NAME[p.phase] || p.phase),
                el("span", {}, bar(p.done, p.total), `${p.done} / ${p.total}`));
  }
  return list;
}

function jobsTable(jobs) {
  const rows = jobs.slice().reverse().map((j) => {
    const state = stateName(j.state);
    return el("tr", {"data-job": j.id},
      el("td", {}, el("a", {href: `#/jobs/${j.id}`}, `#${j.id}`)),
      el("td", {}, j.name || "", el("div", {class: "muted"}, `${j.plan || ""} · scale ${j.scale}`)),
      el("td", {}, el("span", {class: `state ${state}`}, state)),
      el("td", {}, phaseCells(j)),
      el("td", {class: "num"}, TERMINAL.has(state) ? "–" : fmtDuration(j.eta_seconds)),
      el("td", {class: "num"}, j.trials_per_second ? j.trials_per_second.toFixed(1) : "–"));
  });
  return el("table", {id: "jobs"},
    el("thead", {}, el("tr", {}, ["job", "spec", "state", "progress per phase", "ETA", "trials/s"].map(
      (h, i) => el("th", {class: i >= 4 ? "num" : null}, h)))),
    el("tbody", {}, rows.length ? rows : el("tr", {}, el("td", {colspan: 6, class: "muted"}, "No jobs yet: mural job submit SPEC"))));
}

function showList() {
  const main = document.getElementById("main");
  main.replaceChildren(el("h1", {}, "Jobs"), el("section", {}, el("table", {id: "jobs"})),
                       el("h2", {}, "Workers"), el("section", {}, el("table", {id: "workers"})));
  poll(async () => {
    const [jobs, workers] = await Promise.all([api("/api/v1/jobs"), api("/api/v1/workers")]);
    replace("jobs", jobsTable(jobs.jobs || []));
    replace("workers", workersTable(workers.workers || []));
  });
}

// ---- a job ----

function workersTable(workers) {
  const rows = workers.map((w) => el("tr", {},
    el("td", {}, w.name || "", el("div", {class: "muted"}, w.id)),
    el("td", {class: "num"}, w.cores),
    el("td", {}, w.active ? "active" : "idle"),
    el("td", {class: "num"}, num(w.tasks_leased)),
    el("td", {class: "num"}, num(w.results_accepted)),
    el("td", {class: "num"}, `${(num(w.last_seen_ms) / 1000).toFixed(1)} s ago`)));
  return el("table", {id: "workers"},
    el("thead", {}, el("tr", {}, ["worker", "cores", "", "tasks leased", "results accepted", "last seen"].map(
      (h, i) => el("th", {class: [1, 3, 4, 5].includes(i) ? "num" : null}, h)))),
    el("tbody", {}, rows.length ? rows : el("tr", {}, el("td", {colspan: 6, class: "muted"}, "No worker registered."))));
}

function phasesTable(job) {
  let done = 0, total = 0;
  const rows = (job.progress || []).map((p) => {
    done += p.done;
    total += p.total;
    return el("tr", {"data-phase": PHASE_NAME[p.phase]},
      el("td", {}, PHASE_NAME[p.phase] || p.phase),
      el("td", {}, bar(p.done, p.total)),
      el("td", {class: "num done"}, `${p.done} / ${p.total}`));
  });
  return el("div", {id: "phases"},
    el("p", {id: "job-done"}, `${done} / ${total} trials of the phases begun`),
    el("table", {}, el("tbody", {}, rows)));
}

// Per phase and opponent count: done/total and the running success rate.
function countsTable(job) {
  const ks = (job.opponent_counts || []).map(Number);
  const by = {};
  for (const c of job.counts || []) by[`${PHASE_NAME[c.phase]}/${c.opponents}`] = c;
  const rows = PHASES.filter(([, name]) => ks.some((k) => by[`${name}/${k}`])).map(([, name]) =>
    el("tr", {},
      el("th", {}, name),
      ks.map((k) => {
        const c = by[`${name}/${k}`];
        if (!c) return el("td", {class: "num muted"}, "–");
        return el("td", {class: "num", "data-phase": name, "data-k": k},
          el("div", {}, `${c.done} / ${c.total}`),
          el("div", {class: "rate"}, fmtRate(rate(c.successes, c.done))));
      })));
  return el("table", {id: "counts"},
    el("thead", {}, el("tr", {}, el("th", {}, ""), ks.map((k) => el("th", {class: "num"}, `${k} opp`)))),
    el("tbody", {}, rows.length ? rows : el("tr", {}, el("td", {class: "muted"}, "No trials done yet."))));
}

// The running RL success curves, as Figs. 5.1-5.4: success rate so far against RL trials
// run, a line per opponent count.
function curvesSvg(job) {
  const W = 720, H = 320, L = 52, R = 150, T = 16, B = 40;
  const pw = W - L - R, ph = H - T - B;
  const rl = (job.counts || []).filter((c) => c.phase === "PHASE_RL");
  const n = Math.max(1, ...rl.map((c) => c.total));
  const x = (d) => L + (pw * d) / n;
  const y = (r) => T + ph * (1 - r);
  const s = svg("svg", {id: "curves", class: "curves", width: W, height: H, viewBox: `0 0 ${W} ${H}`,
                        role: "img", "aria-label": "running RL success rate per opponent count"});
  for (let i = 0; i <= 5; i++) {
    s.append(svg("line", {x1: L, x2: L + pw, y1: y(i / 5), y2: y(i / 5), stroke: i ? "#e5e7eb" : "#111"}),
             svg("text", {x: L - 6, y: y(i / 5) + 4, "text-anchor": "end"}, (i / 5).toFixed(1)));
  }
  s.append(svg("line", {x1: L, x2: L, y1: T, y2: T + ph, stroke: "#111"}),
           svg("text", {x: L, y: T + ph + 16}, "0"),
           svg("text", {x: L + pw, y: T + ph + 16, "text-anchor": "end"}, n),
           svg("text", {x: L + pw / 2, y: H - 6, "text-anchor": "middle"}, "RL trials run"));
  rl.sort((a, b) => a.opponents - b.opponents).forEach((c, i) => {
    const colour = COLOURS[i % COLOURS.length];
    const points = (c.curve || []).filter((p) => p.done > 0);
    if (points.length) {
      s.append(svg("polyline", {fill: "none", stroke: colour, "stroke-width": 2, "data-k": c.opponents,
                                points: points.map((p) => `${x(p.done).toFixed(1)},${y(p.successes / p.done).toFixed(1)}`).join(" ")}));
    }
    s.append(svg("text", {x: L + pw + 10, y: T + 14 + 18 * i, fill: colour},
                 `${c.opponents} opp: ${fmtRate(rate(c.successes, c.done))} (${c.done})`));
  });
  return s;
}

function casesTable(job) {
  const rows = (job.cases || []).map((c) => el("tr", {},
    el("td", {class: "num"}, c.step), el("td", {}, c.role), el("td", {class: "num"}, num(c.count))));
  return el("table", {id: "cases"},
    el("thead", {}, el("tr", {}, el("th", {class: "num"}, "step"), el("th", {}, "role"), el("th", {class: "num"}, "cases"))),
    el("tbody", {}, rows));
}

// report.json: success rates per mode and count (ours, the dissertation's in brackets) and
// the paired t-tests.
function resultsTables(report) {
  const ks = Object.keys(report.success_rate.rl || report.success_rate.retrieval || {});
  const theirs = report.dissertation_success_rate || {};
  const rates = el("table", {id: "success-rates"},
    el("thead", {}, el("tr", {}, el("th", {}, "mode"), ks.map((k) => el("th", {class: "num"}, `${k} opp`)))),
    el("tbody", {}, ["retrieval", "search", "rl"].map((mode) => el("tr", {},
      el("th", {}, mode),
      ks.map((k) => {
        const v = (report.success_rate[mode] || {})[k];
        const ref = (theirs[mode] || {})[k];
        return el("td", {class: "num"},
          el("span", {class: "rate", "data-mode": mode, "data-k": k}, fmtRate(v)),
          ref === undefined ? null : el("span", {class: "muted"}, ` (${fmtRate(ref)})`));
      })))));
  const tests = el("table", {id: "t-tests"},
    el("thead", {}, el("tr", {}, ["comparison", "opponents", "n", "t", "p"].map((h, i) => el("th", {class: i >= 2 ? "num" : null}, h)))),
    el("tbody", {}, (report.t_tests || []).map((t) => el("tr", {},
      el("td", {}, t.comparison), el("td", {}, t.opponents), el("td", {class: "num"}, t.n),
      el("td", {class: "num"}, Number(t.t).toFixed(3)), el("td", {class: "num"}, Number(t.p).toFixed(4))))));
  return [el("p", {class: "muted"}, "RL: the mean of the last 100 running success rates (§5.3); in brackets the dissertation's."),
          rates, el("h2", {}, "Paired t-tests"), tests];
}

// report.md as HTML: its headings, paragraphs and tables (what experiment/report.cc writes).
function renderMarkdown(text) {
  const out = el("div", {class: "report-md", id: "report-md"});
  const lines = text.split("\n");
  for (let i = 0; i < lines.length; i++) {
    const line = lines[i];
    const h = /^(#{1,3}) (.*)$/.exec(line);
    if (h) {
      out.append(el(`h${h[1].length + 1}`, {}, h[2]));
    } else if (line.startsWith("|")) {
      const table = el("table");
      const cells = (l) => l.replace(/^\||\|$/g, "").split("|").map((c) => c.trim());
      let head = true;
      for (; i < lines.length && lines[i].startsWith("|"); i++) {
        if (/^\|[-| :]+\|$/.test(lines[i])) continue;
        table.append(el("tr", {}, cells(lines[i]).map((c) => el(head ? "th" : "td", {}, c))));
        head = false;
      }
      i--;
      out.append(table);
    } else if (line.trim()) {
      out.append(el("p", {}, line));
    }
  }
  return out;
}

function downloads(job) {
  const base = `/api/v1/jobs/${job.id}/files/`;
  const link = (name, id) => el("a", {href: base + encodeURIComponent(name), download: name, id}, name);
  const links = [link("merged.mpl", "dl-merged")];
  for (const role of job.roles || []) {
    for (const k of job.opponent_counts || []) links.push(link(`rl-${role}-${k}opp.mpl`));
  }
  // §6.1 item 2: each refinement round's plan.
  for (let r = 1; r <= (job.refine_rounds || 0); ++r) links.push(link(`refined-${r}.mpl`, `dl-refined-${r}`));
  links.push(link("report.md", "dl-report-md"), link("report.json"), link("curves.svg", "dl-curves"), link("skeletal.mpl"));
  return el("p", {class: "downloads", id: "downloads"}, links);
}

function showJob(id) {
  const main = document.getElementById("main");
  main.replaceChildren(el("p", {}, el("a", {href: "#/"}, "← all jobs")), el("div", {id: "job"}, el("p", {class: "muted"}, "Loading…")));
  let report = null, reportShown = false;
  poll(async () => {
    const [job, workers] = await Promise.all([api(`/api/v1/jobs/${id}`), api("/api/v1/workers")]);
    const state = stateName(job.state);
    const ended = TERMINAL.has(state);
    if (state === "done" && !report) report = await api(`/api/v1/jobs/${id}/report`);
    if (!document.getElementById("job-head")) {
      document.getElementById("job").replaceChildren(
        el("div", {id: "job-head"}),
        el("section", {}, el("h2", {}, "Progress per phase"), el("div", {id: "phases"})),
        el("section", {}, el("h2", {}, "Per opponent count: trials and running success rate"), el("table", {id: "counts"})),
        el("section", {}, el("h2", {}, "Running RL success curves"), svg("svg", {id: "curves"})),
        el("section", {id: "cases-section", hidden: true}, el("h2", {}, "Cases per step and role of the merged plan"), el("table", {id: "cases"})),
        el("section", {id: "results", hidden: true}),
        el("section", {}, el("h2", {}, "Workers"), el("table", {id: "workers"})));
    }
    replace("job-head", jobHead(job, state));
    replace("phases", phasesTable(job));
    replace("counts", countsTable(job));
    replace("curves", curvesSvg(job));
    if ((job.cases || []).length) {
      document.getElementById("cases-section").hidden = false;
      replace("cases", casesTable(job));
    }
    replace("workers", workersTable(workers.workers || []));
    if (report && !reportShown) {
      const parsed = JSON.parse(report.json);
      const results = document.getElementById("results");
      results.replaceChildren(
        el("h2", {}, "Success rates (report.json)"), ...resultsTables(parsed),
        el("h2", {}, "Downloads"), downloads(job),
        el("h2", {}, "curves.svg"), el("img", {class: "curves", id: "curves-img", alt: "curves.svg", src: `/api/v1/jobs/${id}/files/curves.svg`}),
        el("h2", {}, "report.md"), renderMarkdown(report.markdown || ""));
      results.hidden = false;
      reportShown = true;
    }
    // Polled while it runs; once ended, till its report is shown (a done job's page stays).
    return !ended || (state === "done" && !reportShown);
  });
}

function jobHead(job, state) {
  const head = el("div", {id: "job-head"},
    el("h1", {}, `Job #${job.id}: ${job.name || ""} `, el("span", {class: `state ${state}`, id: "job-state"}, state)),
    el("div", {class: "facts"},
      el("span", {}, "plan ", el("b", {}, job.plan || "")),
      el("span", {}, "scale ", el("b", {}, job.scale)),
      el("span", {}, "roles ", el("b", {}, (job.roles || []).join(", "))),
      el("span", {}, "opponent counts ", el("b", {}, (job.opponent_counts || []).join(", "))),
      el("span", {}, "ETA ", el("b", {id: "job-eta"}, TERMINAL.has(state) ? "–" : fmtDuration(job.eta_seconds))),
      el("span", {}, "trials/s ", el("b", {id: "job-rate"}, job.trials_per_second ? job.trials_per_second.toFixed(1) : "–")),
      el("span", {}, "active workers ", el("b", {}, job.active_workers))));
  // §6.1 item 2: which refinement round the progress below belongs to.
  if (job.refine_rounds) {
    head.querySelector(".facts").append(el("span", {}, "refinement round ",
      el("b", {id: "job-round"}, `${job.refine_round || 0} of ${job.refine_rounds}`)));
  }
  if (job.reason) head.append(el("p", {class: state === "failed" ? "error" : "muted", id: "job-reason"}, job.reason));
  // Only the user role may cancel: a viewer gets no button (and the API refuses it, 403).
  if (session && session.role === "user" && !TERMINAL.has(state)) {
    const button = el("button", {type: "button", class: "danger", id: "cancel"}, "Cancel job");
    button.addEventListener("click", async () => {
      if (!window.confirm(`Cancel job #${job.id}? Its trials are dropped.`)) return;
      button.disabled = true;
      try {
        await post(`/api/v1/jobs/${job.id}/cancel`);
      } catch (e) {
        showError(e);
        button.disabled = false;
      }
    });
    head.append(button);
  }
  return head;
}

// ---- start ----

function route() {
  const m = /^#\/jobs\/(\d+)$/.exec(window.location.hash);
  if (m) showJob(m[1]); else showList();
}

async function start() {
  try {
    session = await api("/api/v1/session");
  } catch (e) {
    showError(e);
    return;
  }
  document.getElementById("who").textContent = `logged in as ${session.role}`;
  const logout = document.getElementById("logout");
  if (session.csrf) {
    logout.hidden = false;
    logout.addEventListener("click", async () => {
      try { await post("/logout"); } finally { window.location.assign("/login"); }
    });
  }
  window.addEventListener("hashchange", route);
  route();
}

document.addEventListener("DOMContentLoaded", start);
